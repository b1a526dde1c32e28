#pragma once
// The simulation: bodies, walls and one contact law, advanced by velocity Verlet. This is the
// kernel's public face: build a World, step it, read its bodies and walls.
#include "dem/clump.hpp"
#include "dem/contact/contact_law.hpp"
#include "dem/contact_engine.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/particles.hpp"
#include "dem/wall.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <variant>
#include <vector>

namespace dem {

/// The contact law of a run, chosen once; particle-wall friction is each wall's own.
struct ContactModel {
  std::variant<HertzMindlinLaw, EepaLaw, EepaRollingCLaw> law;
  FrictionCoefficients particle_friction;
};

struct WorldSettings {
  double time_step = 0;             // s
  Vec3 gravity = Vec3(0, 0, -9.81); // m/s^2
  double skin = 0;                  // m, Verlet skin; 0 picks 0.2 * the smallest radius
  // Time-step check: the step must not exceed `safe_fraction` * sqrt(m*/k), with m* the
  // effective mass of two of the lightest bodies and k the largest contact stiffness at an
  // overlap of `reference_overlap` * the smallest radius (or the largest overlap seen).
  double safe_fraction = 0.3;
  double reference_overlap = 0.1;
  // A contact overlapping more than this fraction of the smaller radius ends the run with an
  // error: such overlaps come from bodies placed inside each other or outside a wall.
  double max_overlap = 0.5;
  // Loops over fewer items run on one thread: waking a thread team costs more than such small
  // work, and far more when the machine is oversubscribed. Results never depend on it.
  std::int64_t parallel_threshold = 2048;
  // Every this many steps bodies are re-sorted in memory by position (0: never). On a fixed
  // step schedule, not at list rebuilds, so that results do not depend on the skin.
  std::uint64_t reorder_interval = 1000;
  // Bodies whose centre leaves this box end the run with an error.
  Vec3 domain_min = Vec3::Constant(-1e3), domain_max = Vec3::Constant(1e3); // m
};

struct TimeStepCheck {
  double critical;       // s, sqrt(m*/k)
  double allowed;        // s, safe_fraction * critical
  double stiffness;      // N/m, k used
  double effective_mass; // kg, m* used
  double overlap;        // m, overlap at which k was evaluated
};

/// Everything that determines how a World continues, for checkpoints (dem/io/checkpoint.hpp).
/// Of `bodies` and `spheres`, World::restore reads back only the arrays of body_state_columns and
/// sphere_state_columns (dem/particles.hpp); the rest follows from the templates.
struct WorldState {
  WorldSettings settings;
  std::vector<BodyTemplate> templates;
  Bodies bodies;
  Spheres spheres;
  std::vector<Wall> walls;
  ContactStats stats;
  double time = 0; // s
  std::uint64_t steps = 0;
  std::uint64_t list_builds = 0;
  bool ready = false; // forces consistent with the state (false: the next step prepares)
  ContactHistoryState contacts;
};

class World {
public:
  World(ContactModel model, WorldSettings settings);
  // A copy is an independent branch of the simulation, contact history included.
  World(const World& other);
  World& operator=(const World& other);
  World(World&&) noexcept = default;
  World& operator=(World&&) noexcept = default;
  ~World() = default;

  Index add_template(BodyTemplate t);
  Index add_body(Index template_id, const Vec3& position, const Quat& orientation = Quat::Identity(),
                 const Vec3& velocity = Vec3::Zero(), const Vec3& angular_velocity = Vec3::Zero());
  std::size_t add_wall(Wall w);

  void step();
  void run(std::uint64_t steps);

  double time() const { return time_; }
  std::uint64_t step_count() const { return steps_; }
  double time_step() const { return settings_.time_step; }
  /// Changes the step between stages (checked against the safe limit at the next step).
  void set_time_step(double dt);
  /// Verlet skin (m; 0: 0.2 of the smallest radius), from now on. Results do not depend on it,
  /// only the speed does.
  void set_skin(double skin);
  /// The Verlet skin in use (m): the settings' skin, or 0.2 of the smallest radius where that is 0.
  double skin() const;
  /// Changes the guards of WorldSettings (safe_fraction, max_overlap), e.g. after a restore.
  void set_guards(double safe_fraction, double max_overlap);
  const WorldSettings& settings() const { return settings_; }

  const Bodies& bodies() const { return bodies_; }
  const Spheres& spheres() const { return spheres_; }
  const std::vector<BodyTemplate>& templates() const { return templates_; }
  Wall& wall(std::size_t i) { return walls_.at(i); }
  const Wall& wall(std::size_t i) const { return walls_.at(i); }
  const std::vector<Wall>& walls() const { return walls_; }
  const NeighborList& neighbor_list() const { return list_; }
  std::uint64_t neighbor_list_builds() const { return list_builds_; }
  const ContactStats& contact_stats() const { return stats_; }

  double translational_kinetic_energy() const; // J
  double rotational_kinetic_energy() const;    // J
  double kinetic_energy() const { return translational_kinetic_energy() + rotational_kinetic_energy(); }
  /// Mean sphere-sphere contacts per body (each contact counted for both bodies).
  double coordination_number() const;
  /// The time-step check at an overlap of `relative_overlap` times the smallest radius.
  TimeStepCheck check_time_step(double relative_overlap) const;

  /// The complete state, contact history included, in the bodies' current memory order.
  WorldState state() const;
  /// A World that continues exactly as the one whose state() `s` is (bitwise, for any thread
  /// count), given the same contact model. Forces are taken from `s`, not recomputed: a
  /// recomputation would advance nothing but could differ in the incremental springs. Throws
  /// InputError if `s` is inconsistent or its history was written by another contact law.
  static World restore(ContactModel model, WorldState s);

private:
  void prepare();
  void rebuild(bool reorder);
  void reorder_bodies();
  bool walls_moved() const;
  void compute_forces(double dt);
  void sum_body_load(std::size_t body); // gravity and the body's sphere loads, about its centre
  void update_spheres(std::size_t body);
  Vec3 body_angular_velocity(std::size_t body) const;
  // The axisymmetric fast path, given the body's symmetry axis k in world coordinates.
  Vec3 axial_angular_velocity(std::size_t body, int k, const Vec3& axis) const;
  void update_axial_spheres(std::size_t body, int k, const Vec3& axis);
  void guard_time_step(double relative_overlap, bool mid_run) const;
  void guard_overlaps() const;

  WorldSettings settings_;
  std::unique_ptr<ContactEngineBase> engine_;
  std::vector<BodyTemplate> templates_;
  Bodies bodies_;
  Spheres spheres_;
  std::vector<Wall> walls_;
  NeighborList list_;
  std::vector<std::uint32_t> near_walls_; // per sphere, bit w: may touch wall w
  std::vector<Vec3> wall_anchor_;         // wall positions at the last list build
  ContactStats stats_;
  double time_ = 0;
  std::uint64_t steps_ = 0;
  std::uint64_t list_builds_ = 0;
  bool ready_ = false; // forces consistent with the current state
};

} // namespace dem
