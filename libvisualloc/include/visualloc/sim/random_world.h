// Randomized worlds: a scenario drawn from a seed, so that no part of the
// localizer is tuned to one rig. Every draw is a valid scenario (scenario.h)
// of the same kind as warehouse_loop: a hall with a central rack block and
// tags on its walls, one lap around the racks.
//
// What is drawn (uniform unless said), within what real AGVs show:
//   hall 24-40 m x 14-22 m, rack block 4-8 m deep, lap clockwise or not
//   tags: size 0.10-0.30 m, every 3-6 m, one or two heights in 0.5-2.6 m
//   rig: 1-4 cameras, each pinhole / plumb_bob / equidistant (fisheye),
//        320x240 .. 1280x1024, hfov 45-100 deg (equidistant 120-180 deg),
//        mild distortion (monotonic over the image), principal point within
//        2 % of the centre; mounted forward, sideways or backward (+-20..35
//        deg), pitched -10..30 deg, 0.25-1.2 m above the floor
//   rates: cameras 5-30 Hz, synchronized (40 %) or at random phases;
//        odometry 20-100 Hz
//   noise: corners 0.15-0.4 px; odometry scale +-2 %, turn scale +-3 %,
//        yaw drift +-0.25 deg/m, distance noise 0.002-0.02 m/sqrt(m) and
//        0-0.005 m/sqrt(rad), heading noise 0.02-0.15 deg/sqrt(m) and
//        0.1-0.6 deg/sqrt(rad) (2.5 deg of heading random walk per 100 m
//        driven at most)
//   speed 0.6-1.5 m/s
// The same seed gives the same world with any standard library (sim/random.h).
#pragma once

#include <cstdint>
#include <string>

#include "visualloc/sim/scenario.h"

namespace visualloc {

// Which camera models a draw may use (the sweep's pinhole-only and
// fisheye-only variants of one world).
enum class RandomRigModels { kAny, kPinholeOnly, kEquidistantOnly };

struct RandomWorldOptions {
  int laps = 1;
  RandomRigModels models = RandomRigModels::kAny;
};

// The world of `seed`. Its name is "random_world_SEED" and its source_file
// "random_world:SEED" (what errors name). Changing `models` redraws only the
// camera models and their lenses: the building, route, mounts, resolutions
// and noise stay those of the seed.
Scenario randomWorldScenario(std::uint64_t seed, const RandomWorldOptions& options = {});

// One line per camera: "front plumb_bob 640x480 hfov 72 deg, yaw 10 pitch 12 deg, z 0.61 m".
std::string describeRig(const Scenario& scenario);
// describeRig plus a line with the tags, rates and noise.
std::string describeWorld(const Scenario& scenario);
// A short label of a rig by camera model: "plumb_bob", "equidistant+pinhole", ...
// (the distinct models, sorted, joined by '+').
std::string rigModelsLabel(const Scenario& scenario);

}  // namespace visualloc
