// The switchable strategy (seed 000 V-B, eq. 7) over every combination of its conditions.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "skytrack/control/tracking_strategy.hpp"
#include "skytrack/core/params.hpp"

namespace skytrack::control {
namespace {

TEST(DistanceBand, IsEquationSeven) {
  const DistanceBand b = distance_band(5.0, StrategyParams{});
  EXPECT_NEAR(b.d_min_m, 5.0 * std::tan(deg_to_rad(20.0)), 1e-12);  // 1.820 m
  EXPECT_NEAR(b.d_max_m, 5.0 * std::tan(deg_to_rad(70.0)), 1e-12);  // 13.737 m
  EXPECT_NEAR(b.d_min_m, 1.8199, 1e-4);
  EXPECT_NEAR(b.d_max_m, 13.7374, 1e-4);
}

// Distance regions a valid target can be in (below/above the band, and whether beyond the hysteresis).
enum Region { kInBand, kBelow, kBelowBeyond, kAbove, kAboveBeyond, kRegions };

// The specification, written out as a literal table: for each current mode, region, acceleration
// pair (exceeds, opposes) = 00 01 10 11 and dwell (not elapsed, elapsed), the next mode.
// O observing, F following. Rows are regions in the order of Region; each row lists
// accel 00 01 10 11, each as two characters (dwell 0, dwell 1).
const char* const kFromHold[kRegions] = {
    "OO OO OO OO",  // in band: observe
    "FF FF FF FF",  // below d_min: follow (back away)
    "FF FF FF FF",
    "FF FF FF OO",  // above d_max: follow unless the target is braking/turning back hard (eq. 7 text)
    "FF FF FF OO",
};
const char* const kFromObserving[kRegions] = {
    "OO OO OO OO",
    "OO OO OO OO",  // just below the band: inside the hysteresis margin, stay
    "OF OF OF OF",  // beyond the margin: follow once the dwell time has passed
    "OO OO OO OO",
    "OF OF OF OO",
};
const char* const kFromFollowing[kRegions] = {
    "FO FO FO FO",  // back in the band: observe once the dwell time has passed
    "FF FF FF FF",
    "FF FF FF FF",
    "FF FF FF FO",  // acceleration condition: observe (after the dwell)
    "FF FF FF FO",
};

TrackingMode expected_mode(TrackingMode current, bool valid, Region r, bool exceeds, bool opposes, bool dwell) {
  if (!valid) return TrackingMode::kHold;
  const char* const* table = current == TrackingMode::kHold        ? kFromHold
                             : current == TrackingMode::kObserving ? kFromObserving
                                                                   : kFromFollowing;
  const int accel = 2 * exceeds + opposes;
  const char c = table[r][3 * accel + dwell];
  return c == 'O' ? TrackingMode::kObserving : TrackingMode::kFollowing;
}

StrategyConditions conditions_for(bool valid, Region r, bool exceeds, bool opposes, bool dwell) {
  StrategyConditions c;
  c.target_valid = valid;
  c.below_d_min = r == kBelow || r == kBelowBeyond;
  c.above_d_max = r == kAbove || r == kAboveBeyond;
  c.beyond_hysteresis = r == kBelowBeyond || r == kAboveBeyond;
  c.accel_exceeds_uav = exceeds;
  c.accel_opposes_uav = opposes;
  c.dwell_elapsed = dwell;
  return c;
}

const TrackingMode kModes[] = {TrackingMode::kHold, TrackingMode::kObserving, TrackingMode::kFollowing};

// Every combination of the 7 boolean conditions, from every mode (3 x 128 = 384 cases). The
// realisable ones (240) are checked against the table; the rest (d both below and above the band,
// or beyond the hysteresis while inside the band) cannot arise from a distance and only have to
// give a defined mode, hold when there is no target.
TEST(NextMode, EveryCombinationOfConditions) {
  int checked = 0, unrealisable = 0;
  for (TrackingMode current : kModes)
    for (int bits = 0; bits < 128; ++bits) {
      StrategyConditions c;
      c.target_valid = bits & 1;
      c.below_d_min = bits & 2;
      c.above_d_max = bits & 4;
      c.beyond_hysteresis = bits & 8;
      c.accel_exceeds_uav = bits & 16;
      c.accel_opposes_uav = bits & 32;
      c.dwell_elapsed = bits & 64;
      const TrackingMode got = next_mode(current, c);
      const bool realisable = !(c.below_d_min && c.above_d_max) &&
                              !(c.beyond_hysteresis && !c.below_d_min && !c.above_d_max);
      if (!realisable) {
        ++unrealisable;
        if (!c.target_valid) {
          EXPECT_EQ(got, TrackingMode::kHold);
        }
        continue;
      }
      const Region r = c.below_d_min ? (c.beyond_hysteresis ? kBelowBeyond : kBelow)
                       : c.above_d_max ? (c.beyond_hysteresis ? kAboveBeyond : kAbove)
                                       : kInBand;
      const TrackingMode want =
          expected_mode(current, c.target_valid, r, c.accel_exceeds_uav, c.accel_opposes_uav, c.dwell_elapsed);
      EXPECT_EQ(got, want) << "from " << to_string(current) << " bits " << bits;
      ++checked;
    }
  EXPECT_EQ(checked, 240);
  EXPECT_EQ(unrealisable, 144);
}

// The same table through SwitchingStrategy::update() with numbers: distances around the eq. 7 band,
// accelerations around a_max, velocities for/against, and times before/after the dwell.
TEST(SwitchingStrategy, NumericInputsRealiseEveryCombination) {
  StrategyParams p;
  p.hysteresis_m = 0.5;
  p.min_dwell_s = 1.0;
  const double h = 5.0;
  const DistanceBand b = distance_band(h, p);
  const double region_d[kRegions] = {0.5 * (b.d_min_m + b.d_max_m), b.d_min_m - 0.2, b.d_min_m - 0.8,
                                     b.d_max_m + 0.2, b.d_max_m + 3.0};
  const Vec2 v_uav(1.0, 0.5);
  int cases = 0;
  for (TrackingMode current : kModes)
    for (int valid = 0; valid < 2; ++valid)
      for (int r = 0; r < kRegions; ++r)
        for (int exceeds = 0; exceeds < 2; ++exceeds)
          for (int opposes = 0; opposes < 2; ++opposes)
            for (int dwell = 0; dwell < 2; ++dwell) {
              SwitchingStrategy s(p);
              // Bring the machine into `current` at t = 10 s.
              StrategyInput setup;
              setup.t = Timestamp::from_seconds(10.0);
              setup.altitude_m = h;
              setup.target_valid = current != TrackingMode::kHold;
              setup.distance_m = current == TrackingMode::kFollowing ? b.d_max_m + 5.0 : region_d[kInBand];
              ASSERT_EQ(s.update(setup).mode, current);

              StrategyInput in;
              in.t = Timestamp::from_seconds(dwell ? 11.5 : 10.5);
              in.target_valid = valid;
              in.altitude_m = h;
              in.distance_m = region_d[r];
              const double a = exceeds ? 1.5 * p.uav_max_accel_m_s2 : 0.5 * p.uav_max_accel_m_s2;
              in.a_world_target_m_s2 = (opposes ? -a : a) * v_uav.normalized();
              in.v_world_uav_m_s = v_uav;
              const StrategyConditions c = s.conditions(in);
              const StrategyConditions want_c = conditions_for(valid, static_cast<Region>(r), exceeds, opposes, dwell);
              EXPECT_EQ(c.below_d_min, want_c.below_d_min);
              EXPECT_EQ(c.above_d_max, want_c.above_d_max);
              EXPECT_EQ(c.beyond_hysteresis, want_c.beyond_hysteresis);
              EXPECT_EQ(c.accel_exceeds_uav, want_c.accel_exceeds_uav);
              EXPECT_EQ(c.accel_opposes_uav, want_c.accel_opposes_uav);
              // From hold the dwell does not matter (the machine re-enters at once).
              if (current != TrackingMode::kHold) {
                EXPECT_EQ(c.dwell_elapsed, want_c.dwell_elapsed);
              }
              const StrategyOutput out = s.update(in);
              EXPECT_EQ(out.mode,
                        expected_mode(current, valid, static_cast<Region>(r), exceeds, opposes, dwell))
                  << "from " << to_string(current) << " valid " << valid << " region " << r << " accel " << exceeds
                  << opposes << " dwell " << dwell;
              EXPECT_EQ(out.switched, out.mode != current);
              ++cases;
            }
  EXPECT_EQ(cases, 3 * 2 * kRegions * 8);
}

TEST(SwitchingStrategy, ThresholdsAreInclusiveAsInThePaper) {
  StrategyParams p;
  p.hysteresis_m = 0.0;  // the paper's rule (the default guards it)
  p.min_dwell_s = 0.0;
  SwitchingStrategy s(p);
  const DistanceBand b = distance_band(5.0, p);
  StrategyInput in;
  in.target_valid = true;
  in.altitude_m = 5.0;
  in.distance_m = b.d_max_m;  // d_min <= d <= d_max observes
  EXPECT_EQ(s.update(in).mode, TrackingMode::kObserving);
  in.distance_m = b.d_min_m;
  EXPECT_EQ(s.update(in).mode, TrackingMode::kObserving);
  in.distance_m = b.d_max_m + 1e-6;
  EXPECT_EQ(s.update(in).mode, TrackingMode::kFollowing);
  // |a| == a_max is not "greater", a . v == 0 is not "< 0".
  in.a_world_target_m_s2 = Vec2(-p.uav_max_accel_m_s2, 0.0);
  in.v_world_uav_m_s = Vec2(1.0, 0.0);
  EXPECT_FALSE(s.conditions(in).accel_exceeds_uav);
  in.a_world_target_m_s2 = Vec2(0.0, -5.0);
  EXPECT_FALSE(s.conditions(in).accel_opposes_uav);
  // Disabled acceleration condition.
  StrategyParams off = p;
  off.acceleration_condition = false;
  in.a_world_target_m_s2 = Vec2(-5.0, 0.0);
  EXPECT_FALSE(SwitchingStrategy(off).conditions(in).accel_exceeds_uav);
}

// A distance that wanders around d_max with noise: the paper's rule switches at every crossing of
// the noise; with the hysteresis and dwell time it switches once per real excursion and
// never twice within the dwell time.
TEST(SwitchingStrategy, HysteresisAndDwellStopChattering) {
  struct Count {
    int switches = 0;
    double shortest_s = 1e9;
  };
  auto run = [](const StrategyParams& p) {
    SwitchingStrategy s(p);
    const DistanceBand b = distance_band(5.0, p);
    Count c;
    double last = -1e9;
    for (int k = 0; k < 600; ++k) {
      StrategyInput in;
      in.t = Timestamp::from_seconds(0.1 * k);
      in.target_valid = true;
      in.altitude_m = 5.0;
      in.distance_m = b.d_max_m + 0.3 * std::sin(0.05 * k) + 0.15 * std::sin(2.7 * k);
      if (s.update(in).switched && k > 0) {
        ++c.switches;
        c.shortest_s = std::min(c.shortest_s, in.t.seconds() - last);
        last = in.t.seconds();
      }
    }
    return c;
  };
  StrategyParams paper;
  paper.hysteresis_m = 0.0;
  paper.min_dwell_s = 0.0;
  StrategyParams guarded;
  guarded.hysteresis_m = 0.4;
  guarded.min_dwell_s = 1.0;
  const Count a = run(paper), b = run(guarded);
  std::printf("switches in 60 s: paper rule %d (shortest %.1f s apart), hysteresis + dwell %d (shortest %.1f s)\n",
              a.switches, a.shortest_s, b.switches, b.shortest_s);
  EXPECT_GT(a.switches, 3 * b.switches);
  EXPECT_LT(a.shortest_s, 0.25);
  EXPECT_GE(b.shortest_s, 1.0 - 1e-9);
  EXPECT_LE(b.switches, 2 * 5);  // five slow excursions beyond d_max + hysteresis: in and out of each
}

TEST(StrategyParams, LoadsThroughTheCoreLoader) {
  auto p = load_params<StrategyParams>(YAML::Load("{theta1_deg: 25, hysteresis_m: 0.3}"), "strategy.yaml");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_NEAR(p->theta1_rad(), deg_to_rad(25.0), 1e-15);
  EXPECT_FALSE(load_params<StrategyParams>(YAML::Load("{theta2_deg: 95}"), "strategy.yaml").ok());
}

}  // namespace
}  // namespace skytrack::control
