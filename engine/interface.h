// An interface maps a user's raw command to an action of the task, shaped by a few parameters
// that the optimizer searches over (its ParamSpace).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "optimizer/param_space.h"

namespace mimi {

class Interface {
 public:
  virtual ~Interface() = default;
  virtual std::string name() const = 0;
  virtual int command_dim() const = 0;
  virtual int action_dim() const = 0;
  const ParamSpace& space() const { return space_; }
  const Eigen::VectorXd& params() const { return params_; }
  // Throws std::invalid_argument for a wrong size or a value outside the space; periodic values
  // are wrapped first, so an angle of 2*pi + 0.1 is taken as 0.1.
  void set_params(const Eigen::VectorXd& params);
  // Throws std::invalid_argument when the command has the wrong size.
  Eigen::VectorXd act(const Eigen::VectorXd& command) const;

 protected:
  explicit Interface(ParamSpace space);
  virtual Eigen::VectorXd map(const Eigen::VectorXd& command) const = 0;
  virtual void on_params_changed() {}

 private:
  ParamSpace space_;
  Eigen::VectorXd params_;
};

// Cursor: rotates the 2-D command by theta in [0, 2pi), one periodic parameter.
class RotationInterface final : public Interface {
 public:
  explicit RotationInterface(double theta = 0.0);
  std::string name() const override { return "rotation"; }
  int command_dim() const override { return 2; }
  int action_dim() const override { return 2; }
  double theta() const { return params()[0]; }

 private:
  Eigen::VectorXd map(const Eigen::VectorXd& command) const override;
  void on_params_changed() override;
  Eigen::Matrix2d rotation_ = Eigen::Matrix2d::Identity();
};

// Lander: a 2x4 matrix (8 parameters in [-1, 1], row-major) from the 4 finger distances to
// (main throttle, lateral); the action is clipped to [-1, 1].
class LinearInterface final : public Interface {
 public:
  using Weights = Eigen::Matrix<double, 2, 4, Eigen::RowMajor>;
  explicit LinearInterface(const Weights& weights = Weights::Zero());
  std::string name() const override { return "linear"; }
  int command_dim() const override { return 4; }
  int action_dim() const override { return 2; }
  const Weights& weights() const { return weights_; }

 private:
  Eigen::VectorXd map(const Eigen::VectorXd& command) const override;
  void on_params_changed() override;
  Weights weights_ = Weights::Zero();
};

// The interface a task uses: "cursor" -> rotation, "lander" -> linear. Throws
// std::invalid_argument for an unknown task.
std::unique_ptr<Interface> make_task_interface(const std::string& task);

}  // namespace mimi
