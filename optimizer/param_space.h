// A box of named parameters; periodic dimensions wrap around (an angle: low and high meet).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace mimi {

struct ParamDim {
  std::string name;
  double low = 0.0;
  double high = 1.0;
  bool periodic = false;
};

struct ParamSpace {
  std::vector<ParamDim> dims;

  int size() const { return static_cast<int>(dims.size()); }
  // Throws std::invalid_argument on an empty space, an empty or repeated name, or low >= high.
  void validate() const;
  // Maps a point to the unit cube and back; periodic coordinates are wrapped into [low, high).
  Eigen::VectorXd to_unit(const Eigen::VectorXd& x) const;
  Eigen::VectorXd from_unit(const Eigen::VectorXd& u) const;
  // Wraps periodic coordinates into [low, high) and clamps the others into [low, high].
  Eigen::VectorXd canonical(const Eigen::VectorXd& x) const;
  bool contains(const Eigen::VectorXd& x) const;
};

// JSON form {"dims": [{"name": "theta", "low": 0, "high": 6.28, "periodic": true}, ...]};
// "periodic" may be left out (false). Parsing validates and throws std::invalid_argument naming
// the field at fault ("dims[1].high: expected a number").
ParamSpace param_space_from_json(const nlohmann::json& j);
nlohmann::json param_space_to_json(const ParamSpace& space);

}  // namespace mimi
