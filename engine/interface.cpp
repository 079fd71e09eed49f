#include "engine/interface.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace mimi {

namespace {
std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}
}  // namespace

Interface::Interface(ParamSpace space) : space_(std::move(space)) {
  space_.validate();
  params_ = Eigen::VectorXd::Zero(space_.size());
}

void Interface::set_params(const Eigen::VectorXd& params) {
  if (params.size() != space_.size())
    throw std::invalid_argument(name() + " interface takes " + std::to_string(space_.size()) +
                                " parameters, got " + std::to_string(params.size()));
  if (!params.allFinite()) throw std::invalid_argument(name() + " interface: non-finite parameter");
  for (int i = 0; i < space_.size(); ++i) {
    const ParamDim& dim = space_.dims[i];
    if (!dim.periodic && (params[i] < dim.low || params[i] > dim.high))
      throw std::invalid_argument(name() + " interface: " + dim.name + " = " + number(params[i]) +
                                  " is outside [" + number(dim.low) + ", " + number(dim.high) +
                                  "]");
  }
  params_ = space_.canonical(params);  // periodic dimensions wrapped into [low, high)
  on_params_changed();
}

Eigen::VectorXd Interface::act(const Eigen::VectorXd& command) const {
  if (command.size() != command_dim())
    throw std::invalid_argument(name() + " interface takes a " + std::to_string(command_dim()) +
                                "-D command, got " + std::to_string(command.size()));
  return map(command);
}

RotationInterface::RotationInterface(double theta)
    : Interface(ParamSpace{{{"theta", 0.0, 2.0 * std::numbers::pi, true}}}) {
  set_params(Eigen::VectorXd::Constant(1, theta));
}

void RotationInterface::on_params_changed() {
  rotation_ = Eigen::Rotation2Dd(theta()).toRotationMatrix();
}

Eigen::VectorXd RotationInterface::map(const Eigen::VectorXd& command) const {
  return rotation_ * command.head<2>();
}

namespace {
ParamSpace linear_space() {
  ParamSpace space;
  for (int row = 0; row < 2; ++row)
    for (int col = 0; col < 4; ++col)
      space.dims.push_back(
          {std::string{'w', static_cast<char>('0' + row), static_cast<char>('0' + col)}, -1.0, 1.0,
           false});
  return space;
}
}  // namespace

LinearInterface::LinearInterface(const Weights& weights) : Interface(linear_space()) {
  set_params(Eigen::Map<const Eigen::Matrix<double, 8, 1>>(weights.data()));
}

void LinearInterface::on_params_changed() {
  weights_ = Eigen::Map<const Weights>(params().data());
}

Eigen::VectorXd LinearInterface::map(const Eigen::VectorXd& command) const {
  return (weights_ * command.head<4>()).cwiseMax(-1.0).cwiseMin(1.0);
}

std::unique_ptr<Interface> make_task_interface(const std::string& task) {
  if (task == "cursor") return std::make_unique<RotationInterface>();
  if (task == "lander") return std::make_unique<LinearInterface>();
  throw std::invalid_argument("unknown task '" + task + "' (expected cursor or lander)");
}

}  // namespace mimi
