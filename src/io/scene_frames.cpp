#include "io/scene_frames.hpp"

#include <filesystem>

#include "engine/scene_build.hpp"

namespace crumble {

namespace {

// The folders must exist before the .pvd writers start their (empty) collections.
const std::string& with_frames_folder(const std::string& dir) {
  std::filesystem::create_directories(dir + "/frames");
  return dir;
}

}  // namespace

FrameSeries::FrameSeries(const std::string& dir, bool contacts,
                         std::vector<std::pair<double, std::string>> frames,
                         std::vector<std::pair<double, std::string>> walls)
    : dir_(with_frames_folder(dir)),
      balls_pvd_(dir + "/frames.pvd", std::move(frames)),
      walls_pvd_(dir + "/walls.pvd", std::move(walls)) {
  if (!contacts) return;
  std::vector<std::pair<double, std::string>> listed;
  for (const auto& [t, name] : balls_pvd_.entries()) {
    const std::string c = contacts_path_for(name);
    if (std::filesystem::exists(dir_ + "/" + c)) listed.emplace_back(t, c);
  }
  contacts_pvd_.emplace(dir_ + "/contacts.pvd", std::move(listed));
}

namespace {

// The ball-ball contacts touching at this step (MODEL section 2): the forces the balls feel,
// springs plus dashpots where the scene has them (MODEL (63)); sliding where the spring's |Fs|
// has reached mu times the normal force (the slip rescaling leaves it within a few ulp of the
// limit, hence the 1e-9 margin).
ContactFrameData contact_network(const Scene& s) {
  ContactFrameData c;
  c.step = s.step;
  c.time = s.time;
  c.x = &s.x;
  const bool laws = !s.pair_extra.empty();
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const Pair& p = s.pairs[k];
    if (!p.state.active) continue;
    const double Fn = laws ? p.state.Fn + s.pair_extra[k].Fdn : p.state.Fn;
    const double Fs = laws ? (p.state.Fs + s.pair_extra[k].Fds).norm() : p.state.Fs.norm();
    c.i.push_back(p.i);
    c.j.push_back(p.j);
    c.normal_force.push_back(Fn);
    c.shear_force.push_back(Fs);
    c.sliding.push_back(p.state.Fs.norm() >= p.law.mu * Fn * (1.0 - 1e-9) && Fn > 0.0 ? 1 : 0);
    c.same_agglomerate.push_back(p.same_agglomerate ? 1 : 0);
  }
  return c;
}

}  // namespace

void FrameSeries::write(const Scene& s, const Fragments& f) {
  // Per ball: the D of its fragment (fragments are labelled by their smallest ball index).
  std::vector<double> D_of_label(s.size(), 0.0), D(s.size());
  for (const Fragment& g : f.list) D_of_label[std::size_t(g.label)] = g.D;
  for (std::size_t a = 0; a < s.size(); ++a) D[a] = D_of_label[std::size_t(f.label[a])];
  std::vector<Index> bi, bj;
  std::vector<std::uint8_t> intact;
  std::vector<double> sigma_ratio, tau_ratio;
  for (const Bond& b : s.bonds) {
    const BondParams& q = s.bond_params[std::size_t(b.material)];
    bi.push_back(b.i);
    bj.push_back(b.j);
    intact.push_back(b.state.intact ? 1 : 0);
    sigma_ratio.push_back(b.state.intact ? bond_sigma_max(b.state) / q.sigma_c : 0.0);
    tau_ratio.push_back(b.state.intact ? bond_tau_max(b.state) / q.tau_c : 0.0);
  }
  FrameData fd;
  fd.step = s.step;
  fd.time = s.time;
  fd.x = &s.x; fd.v = &s.v; fd.w = &s.w; fd.r = &s.r; fd.mass = &s.mass;
  fd.fragment = &f.label; fd.agglomerate = &s.agglomerate; fd.fragment_D = &D;
  fd.bond_i = &bi; fd.bond_j = &bj; fd.bond_intact = &intact;
  fd.bond_sigma_ratio = &sigma_ratio; fd.bond_tau_ratio = &tau_ratio;
  if (has_box(s)) {
    // Quads with corners counter-clockwise seen from inside (right-hand normal inward).
    const Vec3 L = box_lengths(s);
    const Vec3 o(s.walls[0].point.x(), s.walls[2].point.y(), s.walls[4].point.z());
    for (int k = 0; k < 6; ++k) {
      const int a = k / 2, b = (a + 1) % 3, c = (a + 2) % 3;
      Vec3 p0 = o, eb = Vec3::Zero(), ec = Vec3::Zero();
      if (k % 2) p0[a] += L[a];
      eb[b] = L[b];
      ec[c] = L[c];
      if (k % 2) fd.walls.push_back({p0, p0 + ec, p0 + eb + ec, p0 + eb});
      else fd.walls.push_back({p0, p0 + eb, p0 + eb + ec, p0 + ec});
    }
  }
  const std::string name = "frames/" + frame_file_name(s.step);
  write_frame_vtp(dir_ + "/" + name, fd);
  balls_pvd_.add(s.time, name);
  if (!fd.walls.empty()) {
    const std::string walls = walls_path_for(name);
    walls_pvd_.add(s.time, walls);
  }
  if (contacts_pvd_) {
    const std::string contacts = contacts_path_for(name);
    write_contacts_vtp(dir_ + "/" + contacts, contact_network(s));
    contacts_pvd_->add(s.time, contacts);
  }
}

}  // namespace crumble
