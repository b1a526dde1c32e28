#include "dem/world.hpp"

#include "dem/input_error.hpp"
#include "dem/rigid_rotation.hpp"
#include "dem/simulation_error.hpp"
#include "dem/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dem {

namespace {

std::string seconds(double t) {
  std::ostringstream s;
  s.precision(4);
  s << t << " s";
  return s.str();
}

/// Which fast path of the step a body of template t takes (see RotationKind).
RotationKind rotation_kind(const BodyTemplate& t) {
  const Vec3& m = t.principal_inertia;
  if (t.spheres.size() == 1 && t.spheres[0].offset == Vec3::Zero() && m.x() == m.y() && m.y() == m.z())
    return RotationKind::centred_sphere;
  for (int s = 0; s < 3; ++s) {
    const int a = (s + 1) % 3, b = (s + 2) % 3;
    if (m[a] != m[b] || m[s] == m[a]) continue;
    bool on_axis = true;
    for (const auto& cs : t.spheres) on_axis = on_axis && cs.offset[a] == 0 && cs.offset[b] == 0;
    if (on_axis) return static_cast<RotationKind>(static_cast<int>(RotationKind::axial_x) + s);
  }
  return RotationKind::general;
}

/// The entries of body b and its spheres that follow from its template t (body_template_columns,
/// sphere_template_columns): one place for add_body and restore, so both make them alike.
void set_template_columns(Bodies& bodies, Spheres& spheres, Index b, const BodyTemplate& t) {
  bodies.mass[b] = t.mass;
  bodies.principal_inertia[b] = t.principal_inertia;
  bodies.inverse_mass[b] = 1 / t.mass;
  bodies.inverse_inertia[b] = t.principal_inertia.cwiseInverse();
  bodies.rotation_kind[b] = rotation_kind(t);
  Index s = bodies.first_sphere[b];
  for (const auto& cs : t.spheres) {
    spheres.body[s] = b;
    spheres.offset[s] = cs.offset;
    spheres.radius[s] = cs.radius;
    spheres.body_mass[s] = t.mass;
    ++s;
  }
}

int axial_index(RotationKind k) {
  return static_cast<int>(k) - static_cast<int>(RotationKind::axial_x);
}

} // namespace

World::World(ContactModel model, WorldSettings settings) : settings_(settings) {
  if (!(settings_.time_step > 0) || !std::isfinite(settings_.time_step))
    throw InputError("time_step", "must be a positive number of seconds");
  if (!(settings_.skin >= 0)) throw InputError("skin", "must be >= 0 m");
  engine_ = std::visit(
      [&](auto& law) -> std::unique_ptr<ContactEngineBase> {
        using Law = std::decay_t<decltype(law)>;
        return std::make_unique<ContactEngine<Law>>(law, model.particle_friction);
      },
      model.law);
  bodies_.first_sphere.push_back(0);
}

World::World(const World& o)
    : settings_(o.settings_), engine_(o.engine_->clone()), templates_(o.templates_), bodies_(o.bodies_),
      spheres_(o.spheres_), walls_(o.walls_), list_(o.list_), near_walls_(o.near_walls_),
      wall_anchor_(o.wall_anchor_), stats_(o.stats_), time_(o.time_), steps_(o.steps_),
      list_builds_(o.list_builds_), ready_(o.ready_) {}

World& World::operator=(const World& o) {
  if (this != &o) *this = World(o);
  return *this;
}

Index World::add_template(BodyTemplate t) {
  templates_.push_back(std::move(t));
  ready_ = false;
  return static_cast<Index>(templates_.size() - 1);
}

Index World::add_body(Index template_id, const Vec3& position, const Quat& orientation, const Vec3& velocity,
                      const Vec3& angular_velocity) {
  if (template_id >= templates_.size()) throw InputError("body.template", "no such body template");
  const BodyTemplate& t = templates_[template_id];
  const auto b = static_cast<Index>(bodies_.size());
  const std::size_t first = spheres_.size();
  // Every array grows by one body (zero entries: the force, torque and sphere state, which
  // update_spheres and the next force evaluation set), then the state is set and the rest
  // follows from the template.
  resize_columns(bodies_, b + 1, body_state_columns, body_template_columns);
  resize_columns(spheres_, first + t.spheres.size(), sphere_state_columns, sphere_template_columns);
  bodies_.first_sphere.push_back(static_cast<Index>(spheres_.size()));
  const Quat q = orientation.normalized();
  bodies_.id[b] = b;
  bodies_.template_id[b] = template_id;
  bodies_.position[b] = position;
  bodies_.orientation[b] = q;
  bodies_.velocity[b] = velocity;
  // L = R I R^T omega.
  bodies_.angular_momentum[b] = q * (t.principal_inertia.cwiseProduct(q.conjugate() * angular_velocity));
  bodies_.angular_velocity[b] = angular_velocity;
  set_template_columns(bodies_, spheres_, b, t);
  update_spheres(b);
  ready_ = false;
  return b;
}

void World::set_time_step(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("time_step", "must be a positive number of seconds");
  settings_.time_step = dt;
  ready_ = false;
}

void World::set_skin(double skin) {
  if (!(skin >= 0) || !std::isfinite(skin))
    throw InputError("skin", "must be a length >= 0 m (0: 0.2 of the smallest radius)");
  settings_.skin = skin;
  if (ready_) rebuild(false); // the list's reach changes now; forces and contact history do not
}

double World::skin() const {
  if (settings_.skin > 0 || spheres_.radius.empty()) return settings_.skin;
  return 0.2 * *std::min_element(spheres_.radius.begin(), spheres_.radius.end());
}

void World::set_guards(double safe_fraction, double max_overlap) {
  if (!(safe_fraction > 0 && safe_fraction <= 1)) throw InputError("safe_fraction", "must be in (0, 1]");
  if (!(max_overlap > 0 && max_overlap <= 2)) throw InputError("max_overlap", "must be in (0, 2] radii");
  settings_.safe_fraction = safe_fraction;
  settings_.max_overlap = max_overlap;
}

std::size_t World::add_wall(Wall w) {
  walls_.push_back(std::move(w));
  ready_ = false;
  return walls_.size() - 1;
}

// Forced inline into step(), where the rotation kind is already known: as calls, with their
// re-dispatch on the kind, the two were 5 % of a sphere bed's instructions (callgrind).
DEM_ALWAYS_INLINE Vec3 World::body_angular_velocity(std::size_t b) const {
  const RotationKind kind = bodies_.rotation_kind[b];
  if (kind == RotationKind::centred_sphere)
    return bodies_.angular_momentum[b] * bodies_.inverse_inertia[b].x();
  if (kind != RotationKind::general) {
    const int s = axial_index(kind);
    return axial_angular_velocity(b, s, body_axis(bodies_.orientation[b], s));
  }
  return angular_velocity(bodies_.orientation[b], bodies_.angular_momentum[b], bodies_.principal_inertia[b]);
}

DEM_ALWAYS_INLINE Vec3 World::axial_angular_velocity(std::size_t b, int s, const Vec3& axis) const {
  const Vec3& inv = bodies_.inverse_inertia[b];
  return axisymmetric_angular_velocity(axis, bodies_.angular_momentum[b], inv[s], inv[(s + 1) % 3]);
}

DEM_ALWAYS_INLINE void World::update_spheres(std::size_t b) {
  const RotationKind kind = bodies_.rotation_kind[b];
  if (kind != RotationKind::centred_sphere && kind != RotationKind::general) {
    const int k = axial_index(kind);
    update_axial_spheres(b, k, body_axis(bodies_.orientation[b], k));
    return;
  }
  const Vec3& x = bodies_.position[b];
  const Vec3& v = bodies_.velocity[b];
  const Vec3& w = bodies_.angular_velocity[b];
  if (kind == RotationKind::centred_sphere) {
    const Index s = bodies_.first_sphere[b];
    spheres_.position[s] = x;
    spheres_.velocity[s] = v;
    spheres_.omega[s] = w;
    return;
  }
  const Quat& q = bodies_.orientation[b];
  for (Index s = bodies_.first_sphere[b]; s < bodies_.first_sphere[b + 1]; ++s) {
    const Vec3 arm = q * spheres_.offset[s];
    spheres_.position[s] = x + arm;
    spheres_.velocity[s] = v + w.cross(arm);
    spheres_.omega[s] = w;
  }
}

DEM_ALWAYS_INLINE void World::update_axial_spheres(std::size_t b, int k, const Vec3& axis) {
  const Vec3& x = bodies_.position[b];
  const Vec3& v = bodies_.velocity[b];
  const Vec3& w = bodies_.angular_velocity[b];
  for (Index s = bodies_.first_sphere[b]; s < bodies_.first_sphere[b + 1]; ++s) {
    const Vec3 arm = spheres_.offset[s][k] * axis;
    spheres_.position[s] = x + arm;
    spheres_.velocity[s] = v + w.cross(arm);
    spheres_.omega[s] = w;
  }
}

TimeStepCheck World::check_time_step(double relative_overlap) const {
  double r_min = std::numeric_limits<double>::infinity(), m_min = r_min;
  for (const auto& t : templates_) {
    m_min = std::min(m_min, t.mass);
    for (const auto& s : t.spheres) r_min = std::min(r_min, s.radius);
  }
  if (templates_.empty()) return {0, 0, 0, 0, 0};
  const double overlap = relative_overlap * r_min;
  const double m_pair = 0.5 * m_min;
  const ContactGeometry pair{overlap, r_min, r_min, 0.5 * r_min, m_pair, m_min, m_min};
  const ContactGeometry with_wall{overlap, r_min, wall_radius, r_min, m_min, m_min, wall_mass};
  // Take the softer-mass, stiffer-spring combination of the two (the smaller sqrt(m/k)).
  const double k_pair = engine_->max_stiffness(pair), k_wall = engine_->max_stiffness(with_wall);
  const bool pair_worse = m_pair / k_pair < m_min / k_wall;
  const double k = pair_worse ? k_pair : k_wall, m = pair_worse ? m_pair : m_min;
  const double critical = std::sqrt(m / k);
  return {critical, settings_.safe_fraction * critical, k, m, overlap};
}

void World::guard_time_step(double relative_overlap, bool mid_run) const {
  const TimeStepCheck c = check_time_step(relative_overlap);
  if (c.critical == 0 || settings_.time_step <= c.allowed) return;
  std::ostringstream s;
  s.precision(4); // enough digits that a step just above the limit does not print as equal to it
  s << "time step " << settings_.time_step << " s is above the safe limit " << c.allowed
    << " s (= " << settings_.safe_fraction << " sqrt(m*/k) with m* = " << c.effective_mass
    << " kg, k = " << c.stiffness << " N/m at an overlap of " << c.overlap << " m, t = " << seconds(time_)
    << "). Reduce time_step to at most " << c.allowed
    << " s, or use softer contacts (smaller k2 / Young's modulus) or heavier particles.";
  // Before the first step the setting is wrong; mid-run the contacts became deeper than the
  // step allows, which these parameters do to this sample.
  if (mid_run) throw SimulationError("time_step: " + s.str());
  throw InputError("time_step", s.str());
}

void World::guard_overlaps() const {
  if (stats_.max_relative_overlap > settings_.max_overlap) {
    std::ostringstream s;
    s << "a contact overlaps by " << stats_.max_relative_overlap
      << " of the sphere radius at t = " << seconds(time_) << " (limit " << settings_.max_overlap
      << "): bodies were placed overlapping each other or outside a wall, or the loading is far too fast";
    throw SimulationError(s.str());
  }
}

void World::prepare() {
  engine_->resize(spheres_.size(), walls_.size());
  guard_time_step(settings_.reference_overlap, false);
  rebuild(false);
  // A zero step: forces of the current state without advancing the incremental springs, so
  // that re-preparing (after adding a wall, say) does not count a displacement twice.
  compute_forces(0.0);
  guard_overlaps();
  ready_ = true;
}

void World::rebuild(bool reorder) {
  // Failures surface here, once per rebuild rather than every step.
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    const Vec3& x = bodies_.position[b];
    if (!x.allFinite() || !bodies_.velocity[b].allFinite()) {
      std::ostringstream s;
      s << "body " << b << " has a non-finite position or velocity at t = " << seconds(time_)
        << ": the integration has blown up (time step too large for the contact stiffness, or overlapping "
           "initial positions)";
      throw SimulationError(s.str());
    }
    if ((x.array() < settings_.domain_min.array()).any() ||
        (x.array() > settings_.domain_max.array()).any()) {
      std::ostringstream s;
      s << "body " << b << " left the domain at t = " << seconds(time_) << " (position " << x.transpose()
        << " m): a wall is missing or was removed, or the particle was ejected by an excessive overlap";
      throw SimulationError(s.str());
    }
  }
  if (reorder) reorder_bodies();
  const double skin = this->skin();
  NeighborList next;
  next.build(spheres_.position, spheres_.radius, spheres_.body, skin, settings_.parallel_threshold);
  engine_->remap_pairs(list_, next, settings_.parallel_threshold);
  list_ = std::move(next);
  if (walls_.size() > 32) throw InputError("walls", "at most 32 walls are supported");
  near_walls_.assign(spheres_.size(), 0);
  const auto ns = static_cast<std::int64_t>(spheres_.size());
#pragma omp parallel for if (ns > settings_.parallel_threshold) schedule(static)
  for (std::int64_t si = 0; si < ns; ++si) {
    const auto i = static_cast<std::size_t>(si);
    std::uint32_t mask = 0;
    for (std::size_t w = 0; w < walls_.size(); ++w)
      if (std::visit(
              [&](const auto& shape) { return near(shape, spheres_.position[i], spheres_.radius[i], skin); },
              walls_[w].shape))
        mask |= std::uint32_t{1} << w;
    near_walls_[i] = mask;
  }
  wall_anchor_.clear();
  for (const auto& w : walls_) wall_anchor_.push_back(anchor(w));
  ++list_builds_;
  guard_overlaps();
  if (stats_.max_relative_overlap > settings_.reference_overlap)
    guard_time_step(stats_.max_relative_overlap, true);
}

bool World::walls_moved() const {
  const double limit2 = 0.25 * list_.skin() * list_.skin();
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if ((anchor(walls_[w]) - wall_anchor_[w]).squaredNorm() > limit2) return true;
  return false;
}

void World::reorder_bodies() {
  double cell = 0;
  for (const auto& t : templates_) cell = std::max(cell, 2 * t.bounding_radius);
  const std::vector<Index> order = spatial_order(bodies_.position, cell);
  std::vector<Index> sphere_order;
  sphere_order.reserve(spheres_.size());
  for (const Index b : order)
    for (Index s = bodies_.first_sphere[b]; s < bodies_.first_sphere[b + 1]; ++s) sphere_order.push_back(s);
  const std::vector<Index> body_new_of_old = inverse_permutation(order);
  list_ = engine_->renumber(list_, sphere_order, inverse_permutation(sphere_order));

  Bodies& b = bodies_;
  std::vector<Index> first{0};
  for (const Index o : order) first.push_back(first.back() + (b.first_sphere[o + 1] - b.first_sphere[o]));
  b.first_sphere = std::move(first);
  for_each_column([&](const auto& c) { permute(b.*c.array, order); }, body_state_columns,
                  body_template_columns);

  Spheres& s = spheres_;
  for_each_column([&](const auto& c) { permute(s.*c.array, sphere_order); }, sphere_state_columns,
                  sphere_template_columns);
  for (auto& owner : s.body) owner = body_new_of_old[owner];
}

DEM_ALWAYS_INLINE void World::sum_body_load(std::size_t b) {
  Vec3 f = bodies_.mass[b] * settings_.gravity, t = Vec3::Zero();
  if (bodies_.rotation_kind[b] == RotationKind::centred_sphere) { // no arm, no moment of the force
    const Index sphere = bodies_.first_sphere[b];
    bodies_.force[b] = f + spheres_.force[sphere];
    bodies_.torque[b] = spheres_.torque[sphere];
    return;
  }
  const Vec3& x = bodies_.position[b];
  for (Index s = bodies_.first_sphere[b]; s < bodies_.first_sphere[b + 1]; ++s) {
    f += spheres_.force[s];
    t += spheres_.torque[s] + (spheres_.position[s] - x).cross(spheres_.force[s]);
  }
  bodies_.force[b] = f;
  bodies_.torque[b] = t;
}

void World::compute_forces(double dt) {
  const std::int64_t parallel_threshold = settings_.parallel_threshold;
  stats_ = engine_->compute(list_, near_walls_, spheres_, walls_, dt, parallel_threshold);
  const auto nb = static_cast<std::int64_t>(bodies_.size());
#pragma omp parallel for if (nb > parallel_threshold) schedule(dynamic, 1024)
  for (std::int64_t bi = 0; bi < nb; ++bi) sum_body_load(static_cast<std::size_t>(bi));
}

void World::step() {
  if (!ready_) prepare();
  const std::int64_t parallel_threshold = settings_.parallel_threshold;
  const double dt = settings_.time_step, half = 0.5 * dt;
  const auto nb = static_cast<std::int64_t>(bodies_.size());
  // Every per-step loop hands out chunks dynamically rather than halves: the cores of a
  // virtual machine need not run at one speed (the two vCPUs of the benchmark machine, pinned,
  // did 5.5 and 4.4 million sphere-steps/s), and a static split waits for the slower one at
  // every barrier. Each body's update is independent, so the result does not depend on it.
#pragma omp parallel for if (nb > parallel_threshold) schedule(dynamic, 1024)
  for (std::int64_t bi = 0; bi < nb; ++bi) {
    const auto b = static_cast<std::size_t>(bi);
    bodies_.velocity[b] += (half * bodies_.inverse_mass[b]) * bodies_.force[b];
    bodies_.angular_momentum[b] += half * bodies_.torque[b];
    bodies_.position[b] += dt * bodies_.velocity[b];
    const RotationKind kind = bodies_.rotation_kind[b];
    if (kind == RotationKind::centred_sphere) {
      // omega = L / I is constant in the world frame: the exact flow is one rotation by omega dt.
      const Vec3 omega = bodies_.angular_momentum[b] * bodies_.inverse_inertia[b].x();
      bodies_.orientation[b] =
          rigid_detail::renormalized(rigid_detail::rotation_quat(omega * dt) * bodies_.orientation[b]);
      bodies_.angular_velocity[b] = omega;
      update_spheres(b);
      continue;
    }
    if (kind == RotationKind::axial_x || kind == RotationKind::axial_y || kind == RotationKind::axial_z) {
      // The new symmetry axis once, for both omega and the sphere positions.
      const int k = axial_index(kind);
      const Vec3& inv = bodies_.inverse_inertia[b];
      bodies_.orientation[b] = rotate_axisymmetric(bodies_.orientation[b], bodies_.angular_momentum[b], k,
                                                   inv[k], inv[(k + 1) % 3], dt);
      const Vec3 axis = body_axis(bodies_.orientation[b], k);
      bodies_.angular_velocity[b] = axial_angular_velocity(b, k, axis);
      update_axial_spheres(b, k, axis);
      continue;
    }
    bodies_.orientation[b] =
        rotate_free(bodies_.orientation[b], bodies_.angular_momentum[b], bodies_.principal_inertia[b], dt);
    bodies_.angular_velocity[b] = body_angular_velocity(b);
    update_spheres(b);
  }
  for (auto& w : walls_)
    if (w.active) w.translate(dt * w.velocity);
  time_ += dt;
  ++steps_;

  const bool reorder = settings_.reorder_interval > 0 && steps_ % settings_.reorder_interval == 0;
  if (reorder || walls_moved() || list_.needs_rebuild(spheres_.position, parallel_threshold))
    rebuild(reorder);
  stats_ = engine_->compute(list_, near_walls_, spheres_, walls_, dt, parallel_threshold);

  // Each body's load and the closing half kick in one pass over the bodies (compute_forces
  // without its own loop): one barrier and one sweep of the body arrays fewer per step.
#pragma omp parallel for if (nb > parallel_threshold) schedule(dynamic, 1024)
  for (std::int64_t bi = 0; bi < nb; ++bi) {
    const auto b = static_cast<std::size_t>(bi);
    sum_body_load(b);
    bodies_.velocity[b] += (half * bodies_.inverse_mass[b]) * bodies_.force[b];
    bodies_.angular_momentum[b] += half * bodies_.torque[b];
    bodies_.angular_velocity[b] = body_angular_velocity(b);
  }
}

WorldState World::state() const {
  WorldState s;
  s.settings = settings_;
  s.templates = templates_;
  s.bodies = bodies_;
  s.spheres = spheres_;
  s.walls = walls_;
  s.stats = stats_;
  s.time = time_;
  s.steps = steps_;
  s.list_builds = list_builds_;
  s.ready = ready_;
  s.contacts = engine_->export_history(list_);
  return s;
}

World World::restore(ContactModel model, WorldState s) {
  World w(std::move(model), s.settings);
  w.templates_ = std::move(s.templates);
  // The state from `s`, the rest from the templates, exactly as add_body makes it.
  Bodies& o = w.bodies_;
  Spheres& sp = w.spheres_;
  const std::size_t nb = s.bodies.id.size();
  for (const Index t : s.bodies.template_id) {
    if (t >= w.templates_.size()) throw InputError("bodies.template_id", "no such body template");
    o.first_sphere.push_back(o.first_sphere.back() + static_cast<Index>(w.templates_[t].spheres.size()));
  }
  const std::size_t ns = o.first_sphere.back();
  for_each_column(
      [&](const auto& c) {
        if ((s.bodies.*c.array).size() != nb) throw InputError("bodies", "the body arrays differ in length");
        o.*c.array = std::move(s.bodies.*c.array);
      },
      body_state_columns);
  for_each_column(
      [&](const auto& c) {
        if ((s.spheres.*c.array).size() != ns)
          throw InputError("spheres", "the sphere arrays do not match the bodies' templates");
        sp.*c.array = std::move(s.spheres.*c.array);
      },
      sphere_state_columns);
  resize_columns(o, nb, body_template_columns);
  resize_columns(sp, ns, sphere_template_columns);
  for (std::size_t k = 0; k < nb; ++k)
    set_template_columns(o, sp, static_cast<Index>(k), w.templates_[o.template_id[k]]);
  w.walls_ = std::move(s.walls);
  w.stats_ = s.stats;
  w.time_ = s.time;
  w.steps_ = s.steps;
  // A fresh list from the restored positions, carrying the imported history: results do not
  // depend on when the list was built (see tests/system/test_determinism.cpp).
  w.list_ = w.engine_->import_history(s.contacts, ns, w.walls_.size());
  if (s.ready) w.guard_time_step(w.settings_.reference_overlap, false);
  w.rebuild(false);
  w.list_builds_ = s.list_builds; // the restore's own build is not part of the run
  w.ready_ = s.ready;
  return w;
}

void World::run(std::uint64_t steps) {
  for (std::uint64_t i = 0; i < steps; ++i) step();
}

double World::translational_kinetic_energy() const {
  double e = 0;
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    e += 0.5 * bodies_.mass[b] * bodies_.velocity[b].squaredNorm();
  return e;
}

double World::rotational_kinetic_energy() const {
  double e = 0;
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    e += 0.5 * bodies_.angular_momentum[b].dot(bodies_.angular_velocity[b]);
  return e;
}

double World::coordination_number() const {
  return bodies_.size() == 0
             ? 0
             : 2.0 * static_cast<double>(stats_.sphere_contacts) / static_cast<double>(bodies_.size());
}

} // namespace dem
