#include "protocol/stages.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/scene_build.hpp"
#include "protocol/wall_servo.hpp"

namespace crumble {

namespace {

using Clock = std::chrono::steady_clock;

// Sets the wall velocities of a servo stage for the coming step from the stresses at this one.
// `servo_axes`: which axes' walls are servo-controlled (the others keep their velocity).
void servo_walls(Scene& s, const StageSpec& st, const bool servo_axes[3]) {
  const BoxStress b = box_stress(s);
  const ServoParams p{st.confining_stress, st.servo_gain, st.servo_max_speed};
  // The servo's stiffness Kn Nc: the sum of the normal stiffnesses (ball and wall in series) of
  // the wall's touching contacts at this step, so balls of different kn count as they are.
  double Kn_sum[6] = {};
  for (const WallPair& q : s.wall_pairs)
    if (q.state.active) Kn_sum[q.wall] += q.Kn;
  for (int k = 0; k < 6; ++k) {
    const int axis = k / 2;
    if (!servo_axes[axis]) continue;
    Wall& W = s.walls[std::size_t(k)];
    const double area = b.L[(axis + 1) % 3] * b.L[(axis + 2) % 3];
    const double Kn = W.contacts > 0 ? Kn_sum[k] / double(W.contacts) : W.kn;  // mean, N/m
    W.velocity = servo_speed(p, b.sigma_wall[k], area, Kn, W.contacts, s.dt) * W.normal;
  }
}

struct StageRunner {
  StageRunner(Simulation& sim_, const SceneSpec& spec_, const RunHooks& hooks_, const StageSpec& st_)
      : sim(sim_), spec(spec_), hooks(hooks_), st(st_) {}
  Simulation& sim;
  const SceneSpec& spec;
  const RunHooks& hooks;
  const StageSpec& st;
  StageReference ref;
  std::int64_t k = 0;  // steps done in this stage
  std::size_t next_psd = 0;
  double next_frame_strain = 0.0;
  Clock::time_point t0{}, last_progress{};  // set by begin()
  Row last;

  // Called after each step: history rows, PSD snapshots, frames, progress.
  void observe(bool final_row, double fraction, const std::string& detail) {
    const OutputSpec& out = spec.output;
    const bool row_due = final_row || k % out.history_every == 0;
    const double strain = st.kind == StageKind::triaxial
                              ? (ref.L0.z() - box_stress(sim.scene, sim.scene.dt).L.z()) / ref.L0.z()
                              : 0.0;
    // The last row reports step n while the stage stops on the strain at n+1: snapshots up to
    // the stage's target are all written by the end of the stage.
    const double reached = final_row ? std::max(strain, st.axial_strain) : strain;
    const bool psd_due = st.kind == StageKind::triaxial && next_psd < out.psd_at_strain.size() &&
                         reached >= out.psd_at_strain[next_psd];
    const bool frame_due =
        (out.frames_every > 0 && k % out.frames_every == 0) ||
        (st.kind == StageKind::triaxial && out.frames_every_strain > 0.0 && strain >= next_frame_strain);
    if (row_due || psd_due || frame_due) {
      const Fragments now = scene_fragments(sim.scene);
      if (row_due) {
        last = measure(sim, st.name, ref, now);
        if (hooks.row) hooks.row(sim, last);
      }
      while (psd_due && next_psd < out.psd_at_strain.size() && reached >= out.psd_at_strain[next_psd]) {
        if (hooks.psd) hooks.psd(sim, out.psd_at_strain[next_psd], now);
        ++next_psd;
      }
      if (frame_due) {
        if (hooks.frame) hooks.frame(sim, now);
        while (out.frames_every_strain > 0.0 && strain >= next_frame_strain)
          next_frame_strain += out.frames_every_strain;
      }
    }
    if (hooks.should_stop && (k & 255) == 0 && hooks.should_stop()) {
      if (!final_row) {  // leave a row for the step it stopped at
        last = measure(sim, st.name, ref, scene_fragments(sim.scene));
        if (hooks.row) hooks.row(sim, last);
      }
      throw Interrupted("interrupted in stage '" + st.name + "' after step " +
                        std::to_string(sim.scene.step - 1) + "; the files hold every row up to it");
    }
    const auto t = Clock::now();
    if (hooks.progress && (k & 255) == 0 && t - last_progress > std::chrono::seconds(2)) {
      last_progress = t;
      const double sec = std::chrono::duration<double>(t - t0).count();
      hooks.progress({st.name, k, fraction, double(k) / sec, detail});
    }
  }

  // The first step of a stage also fixes its references (SPEC 5: at the start of shearing
  // strains and cumulative energies restart at zero, N_p and the initial PSD are recorded).
  void begin() {
    t0 = last_progress = Clock::now();
    Scene& s = sim.scene;
    s.stage_friction = st.friction ? *st.friction : -1.0;
    s.stage_intra_friction = st.intra_friction ? *st.intra_friction : -1.0;
    s.suspend_breakage = st.unbreakable_bonds;
    update_neighbors(sim, true);
    refresh_pair_friction(s);
    if (!spec.run.dt) s.dt = spec.run.dt_safety * critical_time_step(s);
    ref.L0 = box_lengths(s);
    sim.restart_ledger = true;
  }
  void after_first_step() {
    ref.bonds_intact0 = count_intact(sim.scene);
    ref.fragments0 = scene_fragments(sim.scene).list;
  }

  void one_step(const bool servo_axes[3]) {
    update_neighbors(sim);
    compute_forces(sim);
    if (servo_axes) servo_walls(sim.scene, st, servo_axes);
    advance(sim);
    if (k == 0) after_first_step();
  }
};

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

}  // namespace

std::vector<StageResult> run_stages(Simulation& sim, const SceneSpec& spec, const RunHooks& hooks) {
  std::vector<StageResult> results;
  Scene& s = sim.scene;
  for (const StageSpec& st : spec.stages) {
    StageRunner run(sim, spec, hooks, st);
    run.begin();
    StageResult res;
    res.name = st.name;
    res.friction = st.friction ? *st.friction : -1.0;
    res.dt = s.dt;
    if (st.kind != StageKind::free && !has_box(s))
      throw StageFailure("stage '" + st.name + "' needs the six box walls of [specimen]");

    if (st.kind == StageKind::free) {
      const std::int64_t n = st.steps ? *st.steps : std::max<std::int64_t>(1, std::llround(*st.duration / s.dt));
      for (run.k = 0; run.k < n;) {
        run.one_step(nullptr);
        if (run.k == 0) res.bonds_intact_at_start = run.ref.bonds_intact0;
        ++run.k;
        run.observe(run.k == n, double(run.k) / double(n), "");
      }
    } else if (st.kind == StageKind::isotropic) {
      const bool all[3] = {true, true, true};
      for (Wall& W : s.walls) W.velocity.setZero();
      bool done = false;
      double worst = 0.0, ratio = 0.0;
      while (!done) {
        if (run.k >= st.max_steps)
          throw StageFailure(
              "stage '" + st.name + "' did not reach equilibrium within max_steps = " +
              std::to_string(st.max_steps) + format(": worst wall stress %.3g%% off the target (needs %.3g%%), ", 100.0 * worst, 100.0 * st.stress_tolerance) +
              format("unbalanced ratio %.3g (needs %.3g); raise max_steps or loosen stress_tolerance / unbalanced_ratio", ratio, st.unbalanced_ratio));
        run.one_step(all);
        if (run.k == 0) res.bonds_intact_at_start = run.ref.bonds_intact0;
        ++run.k;
        // Equilibrium check every 100 steps: every wall within tolerance, forces balanced.
        if (run.k % 100 == 0) {
          const BoxStress b = box_stress(s, s.dt);
          worst = 0.0;
          for (double sw : b.sigma_wall) worst = std::max(worst, std::abs(sw - st.confining_stress) / st.confining_stress);
          ratio = unbalanced_force_ratio(s);
          done = worst <= st.stress_tolerance && ratio <= st.unbalanced_ratio;
        }
        run.observe(done, -1.0, format("stress off %.3g%%, unbalanced %.3g", 100.0 * worst, ratio));
      }
    } else {  // triaxial
      const bool lateral[3] = {true, true, false};
      s.walls[4].velocity = st.platen_velocity * s.walls[4].normal;
      s.walls[5].velocity = st.platen_velocity * s.walls[5].normal;
      double strain = 0.0;
      while (strain < st.axial_strain) {
        if (run.k >= st.max_steps)
          throw StageFailure("stage '" + st.name + "' reached only " + format("%.4g axial strain", strain) +
                             " within max_steps = " + std::to_string(st.max_steps));
        run.one_step(lateral);
        if (run.k == 0) res.bonds_intact_at_start = run.ref.bonds_intact0;
        ++run.k;
        strain = (run.ref.L0.z() - box_lengths(s).z()) / run.ref.L0.z();
        run.observe(strain >= st.axial_strain, strain / st.axial_strain, format("axial strain %.4f", strain));
      }
      s.walls[4].velocity.setZero();
      s.walls[5].velocity.setZero();
    }
    res.steps = run.k;
    res.seconds = std::chrono::duration<double>(Clock::now() - run.t0).count();
    res.last = run.last;
    res.bonds_broken = res.bonds_intact_at_start - count_intact(s);
    res.bonds_overstressed = count_overstressed(s);
    s.suspend_breakage = false;
    results.push_back(res);
  }
  return results;
}

}  // namespace crumble
