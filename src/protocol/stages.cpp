#include "protocol/stages.hpp"

#include <chrono>
#include <cmath>

#include "core/number_text.hpp"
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
  StageRunner(Simulation& sim_, const SceneSpec& spec_, const RunHooks& hooks_, const StageSpec& stage_,
              RunProgress& progress_)
      : sim(sim_), spec(spec_), hooks(hooks_), stage(stage_), progress(progress_),
        steps_at_takeover(progress_.steps_in_stage) {}
  Simulation& sim;
  const SceneSpec& spec;
  const RunHooks& hooks;
  const StageSpec& stage;
  RunProgress& progress;
  const std::int64_t steps_at_takeover;  // steps the stage had done when this process took it up
  Clock::time_point t0 = Clock::now(), last_progress = t0;

  double seconds() const {
    return progress.seconds_before + std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // Called after each step: history rows, PSD snapshots, frames, checkpoints, progress.
  void observe(bool final_row, double fraction, const std::string& detail) {
    const OutputSpec& out = spec.output;
    const std::int64_t k = progress.steps_in_stage;
    const bool row_due = final_row || k % out.history_every == 0;
    const double strain = stage.kind == StageKind::triaxial
                              ? (progress.ref.L0.z() - box_stress(sim.scene, sim.scene.dt).L.z()) /
                                    progress.ref.L0.z()
                              : 0.0;
    // The last row reports step n while the stage stops on the strain at n+1: snapshots up to
    // the stage's target are all written by the end of the stage.
    const double reached = final_row ? std::max(strain, stage.axial_strain) : strain;
    const bool psd_due = stage.kind == StageKind::triaxial &&
                         progress.next_psd < out.psd_at_strain.size() &&
                         reached >= out.psd_at_strain[progress.next_psd];
    const bool frame_due =
        (out.frames_every > 0 && k % out.frames_every == 0) ||
        (stage.kind == StageKind::triaxial && out.frames_every_strain > 0.0 &&
         strain >= progress.next_frame_strain);
    if (row_due || psd_due || frame_due) {
      const Fragments now = scene_fragments(sim.scene);
      if (row_due) {
        progress.last = measure(sim, stage.name, progress.ref, now, out.hardin_lower_size);
        if (hooks.row) hooks.row(sim, progress.last);
      }
      while (psd_due && progress.next_psd < out.psd_at_strain.size() &&
             reached >= out.psd_at_strain[progress.next_psd]) {
        if (hooks.psd) hooks.psd(sim, out.psd_at_strain[progress.next_psd], now);
        ++progress.next_psd;
      }
      if (frame_due) {
        if (hooks.frame) hooks.frame(sim, now);
        while (out.frames_every_strain > 0.0 && strain >= progress.next_frame_strain)
          progress.next_frame_strain += out.frames_every_strain;
      }
    }
    if (hooks.should_stop && (k & 255) == 0 && hooks.should_stop()) {
      // The checkpoint first: a resumed run cuts the files back to it, so the extra row left
      // for the step it stopped at is not kept twice.
      if (hooks.checkpoint) hooks.checkpoint(sim, progress, true, seconds());
      if (!final_row) {  // leave a row for the step it stopped at
        progress.last =
            measure(sim, stage.name, progress.ref, scene_fragments(sim.scene), spec.output.hardin_lower_size);
        if (hooks.row) hooks.row(sim, progress.last);
      }
      throw Interrupted("interrupted in stage '" + stage.name + "' after step " +
                        std::to_string(sim.scene.step - 1) + "; the files hold every row up to it");
    }
    if (hooks.checkpoint) hooks.checkpoint(sim, progress, false, seconds());
    const auto t = Clock::now();
    if (hooks.progress && (k & 255) == 0 && t - last_progress > std::chrono::seconds(2)) {
      last_progress = t;
      const double sec = std::chrono::duration<double>(t - t0).count();
      hooks.progress({stage.name, k, fraction, double(k - steps_at_takeover) / sec, detail});
    }
  }

  // The first step of a stage also fixes its references (MODEL section 5: at the start of shearing
  // strains and cumulative energies restart at zero, N_p and the initial PSD are recorded).
  void begin() {
    Scene& s = sim.scene;
    set_stage_friction(s, stage);
    s.suspend_breakage = stage.unbreakable_bonds;
    s.damping = stage.local_damping ? *stage.local_damping : spec.run.local_damping;
    update_neighbors(sim, true);
    refresh_pair_friction(s);
    if (!spec.run.dt) s.dt = spec.run.dt_safety * critical_time_step(s);
    progress.ref.L0 = box_lengths(s);
    sim.restart_ledger = true;
    progress.begun = true;
  }

  void one_step(const bool servo_axes[3]) {
    update_neighbors(sim);
    compute_forces(sim);
    if (servo_axes) servo_walls(sim.scene, stage, servo_axes);
    advance(sim);
    if (progress.steps_in_stage == 0) {
      progress.ref.bonds_intact0 = progress.bonds_intact_at_start = count_intact(sim.scene);
      progress.ref.fragments0 = scene_fragments(sim.scene).list;
    }
    ++progress.steps_in_stage;
  }
};

}  // namespace

void set_stage_friction(Scene& s, const StageSpec& st) {
  s.stage_friction = st.friction ? *st.friction : -1.0;
  s.stage_intra_friction = st.intra_friction ? *st.intra_friction : -1.0;
}

std::vector<StageResult> run_stages(Simulation& sim, const SceneSpec& spec, const RunHooks& hooks,
                                    RunProgress p) {
  Scene& s = sim.scene;
  for (; p.stage < spec.stages.size(); ++p.stage) {
    const StageSpec& st = spec.stages[p.stage];
    StageRunner run(sim, spec, hooks, st, p);
    if (st.kind != StageKind::free && !has_box(s))
      throw StageFailure("stage '" + st.name + "' needs the six box walls of a [specimen] or an [import] box");
    // A stage taken up from a checkpoint continues where it was; a new one starts here.
    const bool fresh = !p.begun;
    if (fresh) run.begin();

    if (st.kind == StageKind::free) {
      // Walls at the scene's velocities (MODEL section 5), also after a stage whose servo or
      // platens moved them: the [[wall]] entries' velocity, box walls at rest.
      if (fresh)
        for (std::size_t k = 0; k < s.walls.size(); ++k) {
          const Array3 v = k < spec.walls.size() ? spec.walls[k].velocity : Array3{};
          s.walls[k].velocity = Vec3(v[0], v[1], v[2]);
        }
      const std::int64_t n = st.steps ? *st.steps : std::max<std::int64_t>(1, std::llround(*st.duration / s.dt));
      while (p.steps_in_stage < n) {
        run.one_step(nullptr);
        run.observe(p.steps_in_stage == n, double(p.steps_in_stage) / double(n), "");
      }
    } else if (st.kind == StageKind::isotropic) {
      const bool all[3] = {true, true, true};
      if (fresh)
        for (Wall& W : s.walls) W.velocity.setZero();
      while (!p.done) {
        if (p.steps_in_stage >= st.max_steps)
          throw StageFailure(
              "stage '" + st.name + "' did not reach equilibrium within max_steps = " +
              std::to_string(st.max_steps) + ": worst wall stress " + short_text(100.0 * p.worst, 3) +
              "% off the target (needs " + short_text(100.0 * st.stress_tolerance, 3) + "%), unbalanced ratio " +
              short_text(p.ratio, 3) + " (needs " + short_text(st.unbalanced_ratio, 3) +
              "); raise max_steps or loosen stress_tolerance / unbalanced_ratio");
        run.one_step(all);
        // Equilibrium check every 100 steps: every wall within tolerance, forces balanced.
        if (p.steps_in_stage % 100 == 0) {
          const BoxStress b = box_stress(s, s.dt);
          p.worst = 0.0;
          for (double sw : b.sigma_wall) p.worst = std::max(p.worst, std::abs(sw - st.confining_stress) / st.confining_stress);
          p.ratio = unbalanced_force_ratio(s);
          p.done = p.worst <= st.stress_tolerance && p.ratio <= st.unbalanced_ratio;
        }
        run.observe(p.done, -1.0,
                    "stress off " + short_text(100.0 * p.worst, 3) + "%, unbalanced " + short_text(p.ratio, 3));
      }
    } else {  // triaxial
      const bool lateral[3] = {true, true, false};
      if (fresh) {
        s.walls[4].velocity = st.platen_velocity * s.walls[4].normal;
        s.walls[5].velocity = st.platen_velocity * s.walls[5].normal;
      }
      const auto axial_strain = [&] { return (p.ref.L0.z() - box_lengths(s).z()) / p.ref.L0.z(); };
      while (axial_strain() < st.axial_strain) {
        if (p.steps_in_stage >= st.max_steps)
          throw StageFailure("stage '" + st.name + "' reached only " + short_text(axial_strain()) + " axial strain" +
                             " within max_steps = " + std::to_string(st.max_steps));
        run.one_step(lateral);
        const double strain = axial_strain();
        run.observe(strain >= st.axial_strain, strain / st.axial_strain, "axial strain " + short_text(strain));
      }
      s.walls[4].velocity.setZero();
      s.walls[5].velocity.setZero();
    }
    StageResult res;
    res.name = st.name;
    res.friction = st.friction ? *st.friction : -1.0;
    res.dt = s.dt;
    res.steps = p.steps_in_stage;
    res.seconds = run.seconds();
    res.last = p.last;
    res.bonds_intact_at_start = p.bonds_intact_at_start;
    res.bonds_broken = res.bonds_intact_at_start - count_intact(s);
    res.bonds_overstressed = count_overstressed(s);
    s.suspend_breakage = false;
    p.results.push_back(res);
    // The next stage starts from scratch (only the finished results carry over).
    std::vector<StageResult> results = std::move(p.results);
    const std::size_t stage = p.stage;  // the loop's ++ moves on to the next stage
    p = RunProgress{};
    p.stage = stage;
    p.results = std::move(results);
    if (hooks.stage_end) {
      RunProgress next = p;
      next.stage = stage + 1;
      if (hooks.stage_end(sim, next)) return p.results;
    }
  }
  return p.results;
}

}  // namespace crumble
