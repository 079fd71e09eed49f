#include "optimizer/param_space.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

namespace mimi {

void ParamSpace::validate() const {
  if (dims.empty()) throw std::invalid_argument("parameter space has no dimensions");
  std::set<std::string> names;
  for (const ParamDim& d : dims) {
    if (d.name.empty()) throw std::invalid_argument("parameter space: a dimension has no name");
    if (!names.insert(d.name).second)
      throw std::invalid_argument("parameter space: dimension name '" + d.name + "' is repeated");
    if (!std::isfinite(d.low) || !std::isfinite(d.high) || !(d.low < d.high))
      throw std::invalid_argument("parameter space: dimension '" + d.name +
                                  "' needs finite low < high");
  }
}

Eigen::VectorXd ParamSpace::canonical(const Eigen::VectorXd& x) const {
  Eigen::VectorXd out(size());
  for (int i = 0; i < size(); ++i) {
    const ParamDim& d = dims[i];
    if (d.periodic) {
      const double span = d.high - d.low;
      double v = std::fmod(x[i] - d.low, span);
      if (v < 0) v += span;
      if (v >= span) v = 0;  // fmod of a tiny negative can round up to span
      out[i] = d.low + v;
    } else {
      out[i] = std::clamp(x[i], d.low, d.high);
    }
  }
  return out;
}

Eigen::VectorXd ParamSpace::to_unit(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd c = canonical(x);
  Eigen::VectorXd u(size());
  for (int i = 0; i < size(); ++i) u[i] = (c[i] - dims[i].low) / (dims[i].high - dims[i].low);
  return u;
}

Eigen::VectorXd ParamSpace::from_unit(const Eigen::VectorXd& u) const {
  Eigen::VectorXd x(size());
  for (int i = 0; i < size(); ++i) x[i] = dims[i].low + u[i] * (dims[i].high - dims[i].low);
  return canonical(x);
}

bool ParamSpace::contains(const Eigen::VectorXd& x) const {
  if (x.size() != size()) return false;
  for (int i = 0; i < size(); ++i) {
    if (!std::isfinite(x[i]) || x[i] < dims[i].low || x[i] > dims[i].high) return false;
    if (dims[i].periodic && x[i] >= dims[i].high) return false;
  }
  return true;
}

ParamSpace param_space_from_json(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("dims"))
    throw std::invalid_argument("missing field 'dims' (expected {\"dims\": [...]})");
  // A mistyped key ("perodic") is refused, as in a study config; "_comment" and the like are not.
  const auto refuse_unknown = [](const nlohmann::json& object, const std::string& at,
                                 std::initializer_list<const char*> known) {
    for (const auto& [key, value] : object.items()) {
      if (key.starts_with("_")) continue;
      if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; }))
        throw std::invalid_argument(at + "unknown key '" + key + "'");
    }
  };
  refuse_unknown(j, "", {"dims"});
  const nlohmann::json& dims = j.at("dims");
  if (!dims.is_array() || dims.empty())
    throw std::invalid_argument("'dims' must be a non-empty array");
  ParamSpace space;
  for (std::size_t i = 0; i < dims.size(); ++i) {
    const std::string at = "dims[" + std::to_string(i) + "]";
    const nlohmann::json& d = dims[i];
    if (!d.is_object()) throw std::invalid_argument(at + ": expected an object");
    refuse_unknown(d, at + ": ", {"name", "low", "high", "periodic"});
    for (const char* key : {"name", "low", "high"})
      if (!d.contains(key)) throw std::invalid_argument(at + ": missing field '" + key + "'");
    ParamDim dim;
    if (!d["name"].is_string()) throw std::invalid_argument(at + ".name: expected a string");
    dim.name = d["name"].get<std::string>();
    if (!d["low"].is_number()) throw std::invalid_argument(at + ".low: expected a number");
    if (!d["high"].is_number()) throw std::invalid_argument(at + ".high: expected a number");
    dim.low = d["low"].get<double>();
    dim.high = d["high"].get<double>();
    if (d.contains("periodic")) {
      if (!d["periodic"].is_boolean())
        throw std::invalid_argument(at + ".periodic: expected true or false");
      dim.periodic = d["periodic"].get<bool>();
    }
    if (!(dim.low < dim.high))
      throw std::invalid_argument(at + " ('" + dim.name + "'): needs low < high");
    // The optimizer works in [0, 1] per dimension: the width must be a number too.
    if (!std::isfinite(dim.high - dim.low))
      throw std::invalid_argument(at + " ('" + dim.name + "'): high - low is too large");
    space.dims.push_back(dim);
  }
  space.validate();
  return space;
}

nlohmann::json param_space_to_json(const ParamSpace& space) {
  nlohmann::json dims = nlohmann::json::array();
  for (const ParamDim& d : space.dims)
    dims.push_back({{"name", d.name}, {"low", d.low}, {"high", d.high}, {"periodic", d.periodic}});
  return {{"dims", dims}};
}

}  // namespace mimi
