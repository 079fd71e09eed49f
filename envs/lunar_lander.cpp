#include "envs/lunar_lander.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mimi {

namespace {
// gym's lander geometry, in pixels.
constexpr std::array<std::array<double, 2>, 6> kLanderPoly = {
    {{-14, 17}, {-17, 0}, {-17, -10}, {17, -10}, {17, 0}, {14, 17}}};
constexpr double kLegAway = 20, kLegDown = 18, kLegW = 2, kLegH = 8;
constexpr double kLegSpringTorque = 40;
constexpr double kSideEngineHeight = 14.0, kSideEngineAway = 12.0;
constexpr double kS = LunarLander::kScale;

// Collision filters: the hull and legs collide with the terrain only.
constexpr std::uint16_t kTerrainBits = 0x0001, kHullBits = 0x0010, kLegBits = 0x0020;

b2Vec2 vec(double x, double y) {
  return b2Vec2(static_cast<float>(x), static_cast<float>(y));
}
}  // namespace

// Hull contact with anything is a crash; legs report ground contact while touching.
class LunarLander::ContactListener : public b2ContactListener {
 public:
  explicit ContactListener(LunarLander& env) : env_(env) {}
  void BeginContact(b2Contact* contact) override { update(contact, true); }
  void EndContact(b2Contact* contact) override { update(contact, false); }

 private:
  void update(b2Contact* contact, bool touching) {
    const b2Body* a = contact->GetFixtureA()->GetBody();
    const b2Body* b = contact->GetFixtureB()->GetBody();
    if (touching && (a == env_.lander_ || b == env_.lander_)) env_.hull_contact_ = true;
    for (int i = 0; i < 2; ++i)
      if (a == env_.legs_[i] || b == env_.legs_[i]) env_.leg_contact_[i] = touching;
  }
  LunarLander& env_;
};

LunarLander::LunarLander(LanderConfig config) : config_(config) {}
LunarLander::~LunarLander() = default;

double LunarLander::pad_center_obs_x() const {
  return (0.5 * (pad_x1_ + pad_x2_) - kWorldW / 2) / (kWorldW / 2);
}

void LunarLander::build_world(Rng& rng) {
  contacts_ = std::make_unique<ContactListener>(*this);
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, -10.0f));
  world_->SetContactListener(contacts_.get());
  hull_contact_ = false;
  leg_contact_ = {false, false};

  // Terrain: 12 random heights, the pad's five set flat, smoothed over neighbours (index -1
  // wraps to the last height, as in the reference code).
  pad_chunk_ = config_.pad == PadPlacement::kRandom ? rng.uniform_int(1, kChunks - 2) : kChunks / 2;
  std::array<double, kChunks + 1> height{};
  for (double& h : height) h = rng.uniform(0.0, kWorldH / 2);
  for (int i = 0; i < kChunks; ++i) chunk_x_[i] = kWorldW / (kChunks - 1) * i;
  pad_x1_ = chunk_x_[pad_chunk_ - 1];
  pad_x2_ = chunk_x_[pad_chunk_ + 1];
  pad_y_ = kWorldH / 4;
  auto wrap = [](int i) { return (i + kChunks + 1) % (kChunks + 1); };
  for (int i = pad_chunk_ - 2; i <= pad_chunk_ + 2; ++i) height[wrap(i)] = pad_y_;
  for (int i = 0; i < kChunks; ++i)
    terrain_y_[i] = 0.33 * (height[wrap(i - 1)] + height[i] + height[i + 1]);

  b2BodyDef moon_def;
  moon_ = world_->CreateBody(&moon_def);
  b2EdgeShape bottom;
  bottom.SetTwoSided(vec(0, 0), vec(kWorldW, 0));
  moon_->CreateFixture(&bottom, 0.0f);
  for (int i = 0; i < kChunks - 1; ++i) {
    b2EdgeShape edge;
    edge.SetTwoSided(vec(chunk_x_[i], terrain_y_[i]), vec(chunk_x_[i + 1], terrain_y_[i + 1]));
    b2FixtureDef fd;
    fd.shape = &edge;
    fd.density = 0.0f;
    fd.friction = 0.1f;
    moon_->CreateFixture(&fd);
  }

  const double initial_y = kWorldH;
  b2BodyDef lander_def;
  lander_def.type = b2_dynamicBody;
  lander_def.position = vec(kWorldW / 2, initial_y);
  lander_ = world_->CreateBody(&lander_def);
  b2Vec2 hull_points[kLanderPoly.size()];
  for (std::size_t i = 0; i < kLanderPoly.size(); ++i)
    hull_points[i] = vec(kLanderPoly[i][0] / kS, kLanderPoly[i][1] / kS);
  b2PolygonShape hull;
  hull.Set(hull_points, static_cast<int>(kLanderPoly.size()));
  b2FixtureDef hull_fd;
  hull_fd.shape = &hull;
  hull_fd.density = 5.0f;
  hull_fd.friction = 0.1f;
  hull_fd.restitution = 0.0f;
  hull_fd.filter.categoryBits = kHullBits;
  hull_fd.filter.maskBits = kTerrainBits;
  lander_->CreateFixture(&hull_fd);
  const double fx = rng.uniform(-kInitialRandom, kInitialRandom);
  const double fy = rng.uniform(-kInitialRandom, kInitialRandom);
  lander_->ApplyForceToCenter(vec(fx, fy), true);

  for (int k = 0; k < 2; ++k) {
    const double i = k == 0 ? -1.0 : 1.0;
    b2BodyDef leg_def;
    leg_def.type = b2_dynamicBody;
    leg_def.position = vec(kWorldW / 2 - i * kLegAway / kS, initial_y);
    leg_def.angle = static_cast<float>(i * 0.05);
    b2Body* leg = world_->CreateBody(&leg_def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(kLegW / kS), static_cast<float>(kLegH / kS));
    b2FixtureDef leg_fd;
    leg_fd.shape = &box;
    leg_fd.density = 1.0f;
    leg_fd.restitution = 0.0f;
    leg_fd.filter.categoryBits = kLegBits;
    leg_fd.filter.maskBits = kTerrainBits;
    leg->CreateFixture(&leg_fd);

    b2RevoluteJointDef joint;
    joint.bodyA = lander_;
    joint.bodyB = leg;
    joint.localAnchorA = vec(0, 0);
    joint.localAnchorB = vec(i * kLegAway / kS, kLegDown / kS);
    joint.enableMotor = true;
    joint.enableLimit = true;
    joint.maxMotorTorque = static_cast<float>(kLegSpringTorque);
    joint.motorSpeed = static_cast<float>(0.3 * i);  // low enough not to jump back into the sky
    joint.lowerAngle = static_cast<float>(k == 0 ? 0.9 - 0.5 : -0.9);
    joint.upperAngle = static_cast<float>(k == 0 ? 0.9 : -0.9 + 0.5);
    world_->CreateJoint(&joint);
    legs_[k] = leg;
  }
}

void LunarLander::reset(std::uint64_t seed) {
  rng_ = Rng(seed);
  build_world(rng_);
  steps_ = 0;
  total_reward_ = 0.0;
  done_ = false;
  // As gym, reset ends with one idle step that fixes the first observation and shaping.
  prev_shaping_ = 0.0;
  step(Eigen::Vector2d::Zero());
  steps_ = 0;
  total_reward_ = 0.0;
  last_step_ = LanderStep{};
}

void LunarLander::update_observation() {
  const b2Vec2 pos = lander_->GetPosition();
  const b2Vec2 vel = lander_->GetLinearVelocity();
  observation_ << (pos.x - kWorldW / 2) / (kWorldW / 2),
      (pos.y - (pad_y_ + kLegDown / kS)) / (kWorldH / 2), vel.x * (kWorldW / 2) / kFps,
      vel.y * (kWorldH / 2) / kFps, lander_->GetAngle(),
      20.0 * lander_->GetAngularVelocity() / kFps, leg_contact_[0] ? 1.0 : 0.0,
      leg_contact_[1] ? 1.0 : 0.0;
}

LanderStep LunarLander::step(const Eigen::Vector2d& raw_action) {
  if (done_) throw std::logic_error("LunarLander::step called on a finished episode");
  const double main = std::isfinite(raw_action[0]) ? std::clamp(raw_action[0], -1.0, 1.0) : 0.0;
  const double lateral = std::isfinite(raw_action[1]) ? std::clamp(raw_action[1], -1.0, 1.0) : 0.0;

  const double angle = lander_->GetAngle();
  const Eigen::Vector2d tip(std::sin(angle), std::cos(angle));
  const Eigen::Vector2d side(-tip.y(), tip.x());
  const double dispersion0 = rng_.uniform(-1.0, 1.0) / kS;
  const double dispersion1 = rng_.uniform(-1.0, 1.0) / kS;
  const b2Vec2 pos = lander_->GetPosition();

  main_power_ = 0.0;
  if (main > 0.0) {
    main_power_ = (std::clamp(main, 0.0, 1.0) + 1.0) * 0.5;  // 0.5..1.0
    const double ox = tip.x() * (4 / kS + 2 * dispersion0) + side.x() * dispersion1;
    const double oy = -tip.y() * (4 / kS + 2 * dispersion0) - side.y() * dispersion1;
    const double impulse = kMainEnginePower * main_power_;
    lander_->ApplyLinearImpulse(vec(-ox * impulse, -oy * impulse), vec(pos.x + ox, pos.y + oy),
                                true);
  }

  side_power_ = 0.0;
  side_direction_ = 0.0;
  if (std::abs(lateral) > 0.5) {
    side_direction_ = lateral > 0 ? 1.0 : -1.0;
    side_power_ = std::clamp(std::abs(lateral), 0.5, 1.0);
    const double away = 3 * dispersion1 + side_direction_ * kSideEngineAway / kS;
    const double ox = tip.x() * dispersion0 + side.x() * away;
    const double oy = -tip.y() * dispersion0 - side.y() * away;
    const double impulse = kSideEnginePower * side_power_;
    const b2Vec2 at =
        vec(pos.x + ox - tip.x() * 17 / kS, pos.y + oy + tip.y() * kSideEngineHeight / kS);
    lander_->ApplyLinearImpulse(vec(-ox * impulse, -oy * impulse), at, true);
  }

  world_->Step(1.0f / kFps, 6 * 30, 2 * 30);
  update_observation();
  ++steps_;

  const LanderObservation& s = observation_;
  const double dx = s[0] - pad_center_obs_x();
  const double shaping = -100 * std::hypot(dx, s[1]) - 100 * std::hypot(s[2], s[3]) -
                         100 * std::abs(s[4]) + 10 * s[6] + 10 * s[7];
  LanderStep out;
  out.reward = shaping - prev_shaping_ - main_power_ * 0.30 - side_power_ * 0.03;
  prev_shaping_ = shaping;

  out.crashed = hull_contact_;
  out.out_of_bounds = std::abs(s[0]) >= 1.0;
  out.at_rest = !lander_->IsAwake();
  if (out.crashed || out.out_of_bounds) {
    out.done = true;
    out.reward = -100;
  }
  if (out.at_rest) {
    out.done = true;
    out.reward = +100;
  }
  const double x = lander_->GetPosition().x;
  out.success = out.at_rest && !out.crashed && leg_contact_[0] && leg_contact_[1] && x >= pad_x1_ &&
                x <= pad_x2_;
  if (steps_ >= config_.max_steps) out.done = true;

  done_ = out.done;
  total_reward_ += out.reward;
  last_step_ = out;
  return out;
}

Scene LunarLander::scene() const {
  const Color sky{12, 14, 30}, ground{205, 205, 210}, flag{230, 200, 20}, pole{240, 240, 240};
  const Color hull_fill{128, 102, 230}, hull_line{77, 77, 128}, flame{255, 150, 40};
  Scene s;
  s.world_min = Eigen::Vector2f(0, 0);
  s.world_max = Eigen::Vector2f(kWorldW, kWorldH);
  s.background = sky;
  for (int i = 0; i < kChunks - 1; ++i) {
    const float x1 = chunk_x_[i], x2 = chunk_x_[i + 1];
    s.add(
        ScenePolygon{{{x1, 0}, {x2, 0}, {x2, float(terrain_y_[i + 1])}, {x1, float(terrain_y_[i])}},
                     ground,
                     true,
                     {},
                     0});
  }
  for (double x : {pad_x1_, pad_x2_}) {
    const float fx = x, y = pad_y_;
    // A flag on the world's right edge (the pad at the last chunk) flies inward, to be seen.
    const float pennant = fx + float(25 / kS) > kWorldW ? -float(25 / kS) : float(25 / kS);
    s.add(ScenePolyline{{{fx, y}, {fx, y + float(50 / kS)}}, pole, float(1.5 / kS)});
    const Eigen::Vector2f top(fx, y + float(50 / kS)), bottom(fx, y + float(40 / kS));
    // The same winding either way (ImGui's anti-aliased fill depends on it).
    s.add(ScenePolygon{{pennant > 0 ? top : bottom,
                        pennant > 0 ? bottom : top,
                        {fx + pennant, y + float(45 / kS)}},
                       flag,
                       true,
                       {},
                       0});
  }
  if (!lander_) return s;

  auto to_world = [](const b2Body* body, double px, double py) {
    const b2Vec2 w = body->GetWorldPoint(vec(px, py));
    return Eigen::Vector2f(w.x, w.y);
  };
  if (main_power_ > 0) {
    const float len = float((10 + 25 * main_power_) / kS);
    s.add(ScenePolygon{{to_world(lander_, -8 / kS, -10 / kS), to_world(lander_, 8 / kS, -10 / kS),
                        to_world(lander_, 0, -10 / kS - len)},
                       flame,
                       true,
                       {},
                       0});
  }
  if (side_power_ > 0) {
    // Firing right (direction +1) pushes the lander right: the nozzle on its left side burns.
    const double sx = -side_direction_ * 17 / kS, dir = -side_direction_;
    const double y = kSideEngineHeight / kS;
    s.add(ScenePolygon{{to_world(lander_, sx, y - 3 / kS), to_world(lander_, sx, y + 3 / kS),
                        to_world(lander_, sx + dir * 14 * side_power_ / kS, y)},
                       flame,
                       true,
                       {},
                       0});
  }
  for (const b2Body* leg : legs_) {
    const double hw = kLegW / kS, hh = kLegH / kS;
    s.add(ScenePolygon{{to_world(leg, -hw, -hh), to_world(leg, hw, -hh), to_world(leg, hw, hh),
                        to_world(leg, -hw, hh)},
                       hull_fill,
                       true,
                       hull_line,
                       float(1.0 / kS)});
  }
  ScenePolygon hull{{}, hull_fill, true, hull_line, float(1.5 / kS)};
  for (const auto& p : kLanderPoly) hull.points.push_back(to_world(lander_, p[0] / kS, p[1] / kS));
  s.add(hull);
  return s;
}

}  // namespace mimi
