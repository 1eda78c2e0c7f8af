#include "chaostrack/sim/maneuver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace chaostrack::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
// Guided angles must stay clear of 90 deg, where Eq. 38 is singular.
constexpr double kMaxGuidedAngle = 85.0 * kDegToRad;

void require_finite(double value, const char *what) {
  if (!std::isfinite(value))
    throw std::invalid_argument(fmt::format("{} must be finite, got {}", what, value));
}

void validate_goal(const ManeuverGoal &g, const GuidedManeuver &m, std::size_t index) {
  const auto fail = [&](const std::string &what) {
    throw std::invalid_argument(fmt::format("maneuver segment {} ({}): {}", index, m.name, what));
  };
  if (!std::isfinite(g.value))
    fail(fmt::format("the goal must be finite, got {}", g.value));
  switch (g.kind) {
  case ManeuverGoal::heading_change:
    if (!(g.value > 0.0))
      fail(fmt::format("heading_change {} deg must be positive (the bank's sign gives the "
                       "direction)",
                       g.value / kDegToRad));
    [[fallthrough]];
  case ManeuverGoal::heading:
    if (m.bank == 0.0)
      fail("a turn to a heading needs a bank (positive: counterclockwise seen from above)");
    break;
  case ManeuverGoal::altitude:
    if (!m.flight_path_angle || *m.flight_path_angle == 0.0)
      fail("a climb or descent to an altitude needs a non-zero flight-path angle");
    break;
  case ManeuverGoal::speed:
    if (!m.speed || *m.speed != g.value)
      fail("a speed goal must be the maneuver's target speed");
    break;
  }
}

void validate_segment(const ManeuverSegment &s, std::size_t index) {
  const auto *route = std::get_if<WaypointRoute>(&s.action);
  const bool open = (s.goal || route) && s.duration == 0.0; // until the goal or last waypoint
  if (!open && (!std::isfinite(s.duration) || !(s.duration > 0.0)))
    throw std::invalid_argument(fmt::format(
        "maneuver segment {}: duration must be positive and finite, got {} s", index, s.duration));
  if (s.duration > kMaxFlightDuration)
    throw std::invalid_argument(fmt::format("maneuver segment {}: duration {} s exceeds the "
                                            "longest flight, {} s",
                                            index, s.duration, kMaxFlightDuration));
  if (const auto *raw = std::get_if<RawControls>(&s.action)) {
    if (s.goal)
      throw std::invalid_argument(
          fmt::format("maneuver segment {}: raw controls cannot fly to a goal", index));
    try {
      Uav3Dof::check_control(raw->control);
    } catch (const std::invalid_argument &e) {
      throw std::invalid_argument(fmt::format("maneuver segment {}: {}", index, e.what()));
    }
    return;
  }
  if (route) {
    if (s.goal)
      throw std::invalid_argument(
          fmt::format("maneuver segment {}: a waypoint route ends at its last waypoint; it takes "
                      "no other goal",
                      index));
    try {
      route->validate();
    } catch (const std::invalid_argument &e) {
      throw std::invalid_argument(fmt::format("maneuver segment {}: {}", index, e.what()));
    }
    return;
  }
  const auto &m = std::get<GuidedManeuver>(s.action);
  if (!std::isfinite(m.bank) || std::abs(m.bank) > kMaxGuidedAngle)
    throw std::invalid_argument(
        fmt::format("maneuver segment {} ({}): bank {} deg must be within +-85 deg", index, m.name,
                    m.bank / kDegToRad));
  if (m.flight_path_angle &&
      (!std::isfinite(*m.flight_path_angle) || std::abs(*m.flight_path_angle) > kMaxGuidedAngle))
    throw std::invalid_argument(
        fmt::format("maneuver segment {} ({}): flight-path angle {} deg must be within +-85 deg",
                    index, m.name, *m.flight_path_angle / kDegToRad));
  if (m.speed && (!std::isfinite(*m.speed) || !(*m.speed > 0.0)))
    throw std::invalid_argument(
        fmt::format("maneuver segment {} ({}): target speed must be positive, got {} m/s", index,
                    m.name, *m.speed));
  if (s.goal)
    validate_goal(*s.goal, m, index);
}
} // namespace

GuidedManeuver level_flight() { return {"level", 0.0, 0.0, std::nullopt}; }
GuidedManeuver level_turn(double bank_deg) {
  return {"turn", bank_deg * kDegToRad, 0.0, std::nullopt};
}
GuidedManeuver climb(double flight_path_angle_deg) {
  return {flight_path_angle_deg >= 0 ? "climb" : "dive", 0.0, flight_path_angle_deg * kDegToRad,
          std::nullopt};
}
GuidedManeuver speed_change(double target_speed) {
  return {"speed", 0.0, std::nullopt, target_speed};
}

void GuidanceLaw::validate() const {
  require_finite(k_theta, "guidance k_theta");
  require_finite(k_speed, "guidance k_speed");
  require_finite(max_climb_rate, "guidance max_climb_rate");
  if (!(k_theta > 0.0) || !(k_speed > 0.0) || !(max_climb_rate > 0.0))
    throw std::invalid_argument(fmt::format(
        "guidance gains must be positive, got k_theta = {}, k_speed = {}, max_climb_rate = {}",
        k_theta, k_speed, max_climb_rate));
  for (double v : {F_min, F_max, T_min, T_max})
    require_finite(v, "guidance load-factor limit");
  if (!(F_min < F_max) || !(T_min < T_max))
    throw std::invalid_argument(fmt::format(
        "guidance limits inverted: F in [{}, {}], T in [{}, {}]", F_min, F_max, T_min, T_max));
}

UavControl GuidanceLaw::control(const GuidedManeuver &m, const Eigen::Ref<const Eigen::VectorXd> &x,
                                double g) const {
  const double v = x[3], theta = x[4];
  double theta_rate = 0.0;
  if (m.flight_path_angle)
    theta_rate =
        std::clamp(k_theta * (*m.flight_path_angle - theta), -max_climb_rate, max_climb_rate);
  // theta' = g/v (T cos(phi) - cos(theta))  =>  T for the wanted theta'.
  const double T =
      std::clamp((std::cos(theta) + v * theta_rate / g) / std::cos(m.bank), T_min, T_max);
  double F = std::sin(theta); // v' = g (F - sin(theta)) = 0 holds the speed
  if (m.speed)
    F += k_speed * (*m.speed - v) / g;
  return {std::clamp(F, F_min, F_max), T, m.bank};
}

ControlSchedule::ControlSchedule(std::vector<ManeuverSegment> segments, GuidanceLaw law)
    : law_(law) {
  law_.validate();
  for (auto &s : segments)
    append(std::move(s));
}

void ControlSchedule::append(ManeuverSegment segment) {
  validate_segment(segment, segments_.size());
  if (segments_.size() >= kMaxSegments)
    throw std::invalid_argument(
        fmt::format("a schedule has at most {} maneuver segments", kMaxSegments));
  if (duration() + segment.duration > kMaxFlightDuration)
    throw std::invalid_argument(fmt::format(
        "maneuver segment {}: the flight would last {} s, longer than the longest flight, {} s",
        segments_.size(), duration() + segment.duration, kMaxFlightDuration));
  ends_.push_back(duration() + segment.duration);
  goals_ += segment.goal || std::holds_alternative<WaypointRoute>(segment.action) ? 1 : 0;
  segments_.push_back(std::move(segment));
}

void ControlSchedule::append(const ControlSchedule &other) {
  for (const auto &s : other.segments())
    append(s);
}

double ControlSchedule::duration() const { return ends_.empty() ? 0.0 : ends_.back(); }

std::size_t ControlSchedule::segment_at(double t) const {
  if (segments_.empty())
    throw std::logic_error("control schedule is empty");
  if (has_goals())
    throw std::logic_error("a schedule with goals is flown by a ScheduleCursor");
  // A sample within rounding of a boundary belongs to the next segment.
  const double eps = 1e-9 * std::max(1.0, duration());
  const auto it = std::upper_bound(ends_.begin(), ends_.end(), t + eps);
  return std::min<std::size_t>(it - ends_.begin(), segments_.size() - 1);
}

UavControl ControlSchedule::control_at(double t, const Eigen::Ref<const Eigen::VectorXd> &x,
                                       double gravity) const {
  const auto &action = segments_[segment_at(t)].action;
  if (const auto *raw = std::get_if<RawControls>(&action))
    return raw->control;
  return law_.control(std::get<GuidedManeuver>(action), x, gravity);
}

ScheduleCursor::ScheduleCursor(const ControlSchedule &schedule) : schedule_(schedule) {
  if (schedule.empty())
    throw std::logic_error("control schedule is empty");
}

std::string ScheduleCursor::describe(std::size_t index) const {
  const auto &action = schedule_.segments()[index].action;
  const auto *m = std::get_if<GuidedManeuver>(&action);
  return fmt::format("maneuver {} ({})", index + 1,
                     m                                               ? m->name
                     : std::holds_alternative<WaypointRoute>(action) ? "waypoints"
                                                                     : "raw");
}

void ScheduleCursor::end_route() {
  if (!in_route_)
    return;
  in_route_ = false;
  warnings_.insert(warnings_.end(), route_.warnings().begin(), route_.warnings().end());
  passes_.insert(passes_.end(), route_.passes().begin(), route_.passes().end());
}

std::vector<std::string> ScheduleCursor::warnings() const {
  auto out = warnings_;
  if (in_route_)
    out.insert(out.end(), route_.warnings().begin(), route_.warnings().end());
  return out;
}

std::vector<WaypointPass> ScheduleCursor::waypoint_passes() const {
  auto out = passes_;
  if (in_route_)
    out.insert(out.end(), route_.passes().begin(), route_.passes().end());
  return out;
}

void ScheduleCursor::start(std::size_t index, double t,
                           const Eigen::Ref<const Eigen::VectorXd> &x) {
  index_ = index;
  start_ = t;
  const auto &seg = schedule_.segments()[index];
  if (const auto *route = std::get_if<WaypointRoute>(&seg.action)) {
    route_.start(*route, index + 1, t, x);
    in_route_ = true;
  }
  if (!seg.goal)
    return;
  const auto &m = std::get<GuidedManeuver>(seg.action);
  const auto &g = *seg.goal;
  switch (g.kind) {
  case ManeuverGoal::heading_change:
    direction_ = m.bank > 0 ? 1.0 : -1.0; // psi' has the sign of the bank (Eq. 38)
    target_ = x[5] + direction_ * g.value;
    break;
  case ManeuverGoal::heading: {
    direction_ = m.bank > 0 ? 1.0 : -1.0;
    double turn = direction_ * (g.value - x[5]); // what is left to turn, in [0, 2 pi)
    turn -= 2 * kPi * std::floor(turn / (2 * kPi));
    target_ = x[5] + direction_ * turn;
    break;
  }
  case ManeuverGoal::altitude:
    direction_ = g.value >= x[2] ? 1.0 : -1.0;
    if (direction_ * *m.flight_path_angle < 0)
      throw std::invalid_argument(fmt::format(
          "{} starts at z = {:.6g} m, {} its target {:.6g} m, but its flight-path angle {:.6g} deg "
          "flies away from it",
          describe(index), x[2], direction_ > 0 ? "below" : "above", g.value,
          *m.flight_path_angle / kDegToRad));
    target_ = g.value;
    break;
  case ManeuverGoal::speed:
    target_ = g.value;
    break;
  }
}

bool ScheduleCursor::time_up(double t) const {
  const auto &seg = schedule_.segments()[index_];
  // As segment_at: a sample within rounding of a boundary belongs to the next.
  const double eps = 1e-9 * std::max(1.0, schedule_.duration());
  return (seg.duration > 0 && t + eps >= start_ + seg.duration) ||
         (seg.goal && t + eps >= start_ + kMaxGoalDuration);
}

bool ScheduleCursor::goal_reached(const Eigen::Ref<const Eigen::VectorXd> &x) const {
  const auto &goal = schedule_.segments()[index_].goal;
  if (!goal)
    return false;
  switch (goal->kind) {
  case ManeuverGoal::heading_change:
  case ManeuverGoal::heading:
    return direction_ * (x[5] - target_) >= 0;
  case ManeuverGoal::altitude:
    return direction_ * (x[2] - target_) >= 0;
  case ManeuverGoal::speed:
    break;
  }
  return std::abs(x[3] - target_) <= ManeuverGoal::speed_tolerance;
}

UavControl ScheduleCursor::control(double t, const Eigen::Ref<const Eigen::VectorXd> &x,
                                   double gravity) {
  if (!started_) {
    started_ = true;
    start(0, t, x);
  }
  const auto &segments = schedule_.segments();
  while (!finished_) {
    const auto &seg = segments[index_];
    const bool reached = in_route_ ? route_.advance(t, x) : goal_reached(x);
    const bool by_time = time_up(t);
    if (!reached && !by_time)
      break;
    if (in_route_) {
      route_.abandon(t, "ended by its duration");
      end_route();
    }
    if (seg.goal && !reached)
      warnings_.push_back(
          fmt::format("{} did not reach its goal: it ended by its {} at t = {:.6g} s",
                      describe(index_), seg.duration > 0 ? "duration" : "time limit of 3600 s", t));
    if (index_ + 1 == segments.size()) {
      finished_ = true;
      break;
    }
    // A duration ends at the exact sum of the durations (no drift to the samples).
    const bool route_ended = reached && std::holds_alternative<WaypointRoute>(seg.action);
    start(index_ + 1, seg.goal || route_ended ? t : start_ + seg.duration, x);
  }
  const auto &action = segments[index_].action;
  if (const auto *raw = std::get_if<RawControls>(&action))
    return raw->control;
  if (std::holds_alternative<WaypointRoute>(action)) // after the last waypoint: wings level
    return in_route_ ? route_.control(schedule_.guidance(), t, x, gravity)
                     : schedule_.guidance().control({"waypoints", 0.0, {}, {}}, x, gravity);
  return schedule_.guidance().control(std::get<GuidedManeuver>(action), x, gravity);
}

std::optional<std::string> ScheduleCursor::unfinished(double t) const {
  if (!finished_ && in_route_)
    return fmt::format("{} had not reached waypoint {} of {} when the flight ended at t = {:.6g} s",
                       describe(index_), route_.leg() + 1,
                       std::get<WaypointRoute>(schedule_.segments()[index_].action).points.size(),
                       t);
  if (finished_ || !started_ || !schedule_.segments()[index_].goal)
    return std::nullopt;
  return fmt::format("{} had not reached its goal when the flight ended at t = {:.6g} s",
                     describe(index_), t);
}

void RandomManeuverOptions::validate() const {
  const auto positive = [](double v, const char *what) {
    if (!std::isfinite(v) || !(v > 0.0))
      throw std::invalid_argument(
          fmt::format("random maneuvers: {} must be positive and finite, got {}", what, v));
  };
  positive(duration, "duration");
  positive(min_segment, "min_segment");
  positive(max_segment, "max_segment");
  positive(max_bank_deg, "max_bank_deg");
  positive(max_flight_path_deg, "max_flight_path_deg");
  positive(min_speed, "min_speed");
  positive(max_speed, "max_speed");
  if (min_segment > max_segment)
    throw std::invalid_argument(fmt::format(
        "random maneuvers: min_segment {} exceeds max_segment {}", min_segment, max_segment));
  if (duration > kMaxFlightDuration)
    throw std::invalid_argument(
        fmt::format("random maneuvers: duration {} s exceeds the longest flight, {} s", duration,
                    kMaxFlightDuration));
  if (duration / min_segment > static_cast<double>(kMaxSegments))
    throw std::invalid_argument(
        fmt::format("random maneuvers: duration {} s in segments of at least {} s makes more "
                    "than {} segments",
                    duration, min_segment, kMaxSegments));
  if (min_speed > max_speed)
    throw std::invalid_argument(
        fmt::format("random maneuvers: min_speed {} exceeds max_speed {}", min_speed, max_speed));
  if (max_bank_deg > 85.0 || max_flight_path_deg > 85.0)
    throw std::invalid_argument(
        fmt::format("random maneuvers: max_bank_deg {} and max_flight_path_deg {} must be <= 85",
                    max_bank_deg, max_flight_path_deg));
}

ControlSchedule random_maneuvers(const RandomManeuverOptions &o) {
  o.validate();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const auto sign = [&] { return unit(rng) < 0.5 ? -1.0 : 1.0; };
  const double min_bank = std::min(15.0, o.max_bank_deg);
  const double min_path = std::min(5.0, o.max_flight_path_deg);

  ControlSchedule schedule;
  double t = 0.0;
  while (t < o.duration) {
    double d = uniform(o.min_segment, o.max_segment);
    if (t + d > o.duration || o.duration - (t + d) < 0.5 * o.min_segment)
      d = o.duration - t; // the last segment ends exactly at the total duration
    GuidedManeuver m;
    switch (static_cast<int>(unit(rng) * 5.0)) {
    case 0:
      m = level_flight();
      break;
    case 1:
      m = level_turn(sign() * uniform(min_bank, o.max_bank_deg));
      break;
    case 2:
      m = climb(sign() * uniform(min_path, o.max_flight_path_deg));
      break;
    case 3:
      m = speed_change(uniform(o.min_speed, o.max_speed));
      break;
    default: // spatial combination: a climbing or descending turn
      m = level_turn(sign() * uniform(min_bank, o.max_bank_deg));
      m.name = "climbing-turn";
      m.flight_path_angle = sign() * uniform(min_path, o.max_flight_path_deg) * kDegToRad;
      break;
    }
    schedule.append(ManeuverSegment{d, m});
    t += d;
  }
  return schedule;
}

} // namespace chaostrack::sim
