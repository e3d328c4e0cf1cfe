#pragma once
/// \file ConfigParameters.hpp
/// The one mapping from a run's configuration to the parameters of its System; the
/// preparation and the loading differ only in the friction coefficient and the local damping.
#include "host/System.hpp"
#include "host/config/Config.hpp"

namespace gavel::host {

/// The System's parameters for `config` with friction coefficient `friction` mu [1] and local
/// damping `alpha` [1] (translational and rotational alike).
inline SystemParameters systemParameters(const Config& config, double friction, double alpha) {
  SystemParameters p;
  p.contact.normal_stiffness = config.contact.normal_stiffness;
  p.contact.tangential_stiffness = config.contact.tangential_stiffness;
  p.contact.wall_stiffness = config.contact.wall_stiffness;
  p.contact.friction = friction;
  p.damping.translational = p.damping.rotational = alpha;
  p.skin = config.neighbor.skin;
  p.neighbor_capacity = config.neighbor.capacity;
  p.reorder = config.neighbor.reorder;
  p.batch_steps = config.neighbor.batch_steps;
  // "auto": the System chooses for its backend and N (host/System.hpp chooseStepPath)
  p.step_path = config.run.step_kernel == "resident"   ? StepPath::Resident
                : config.run.step_kernel == "launches" ? StepPath::Launches
                                                       : StepPath::Auto;
  p.resident_teams = config.run.resident_teams;
  return p;
}

} // namespace gavel::host
