// Test support (header-only, tests only): binds the README's figures to the
// code that produces them.
//
// doc/figures.yaml holds every figure the README claims, as measured by
// `scripts/benchmark` over several seeds: per figure the smallest and the
// largest value seen (the README shows the worse end). The README's figure tables are rendered from that file
// (scripts/lib/figures.py; `readme_figures_test` fails when they differ), so a
// claim can only come from a benchmark run, and the end-to-end tests check
// every claim against what the code does now:
//
//   checkFigure("loop_sightings.ekf.pos_rmse_m", measured, Band::kError);
//
// - In a normal test run, the measured value must lie within the claim's
//   band: an error or a ratio within [min / 1.3, max * 1.3] (worse than the
//   claim is a regression, far better means the claim is stale), a time to
//   recover within [min / 2, max * 2], a fraction (0..1) within 0.02 of
//   [min, max], a count exactly within [min, max]. A figure missing from doc/figures.yaml fails ("run
//   scripts/benchmark").
// - Under the sanitizers (scripts/test's asan step) the band is not checked
//   (another compiler's rounding; see below): the normal step checks it.
// - With VISUALLOC_FIGURES_OUT=FILE in the environment (what scripts/benchmark
//   sets), the value is appended to FILE as "key value" and not checked: the
//   benchmark is measuring the claims.
//
// The seed of the simulated runs is VISUALLOC_FIGURES_SEED (default 3, the
// one CI runs); the benchmark runs each of the seeds in doc/figures.yaml.
#pragma once

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

namespace visualloc::testing {

// How far a measured figure may be from its claim.
enum class Band {
  kError,     // an error or a cost: [min / 1.3, max * 1.3]
  kRecovery,  // a time to recover: [min / 2, max * 2]
  kRatio,     // a ratio or a consistency statistic (NEES): [min / 1.3, max * 1.3]
  kFraction,  // a share in 0..1 (detections kept): [min - 0.02, max + 0.02]
  kCount,     // a number of worlds, tags, cameras: exactly [min, max]
};

struct Claim {
  double min = 0.0, max = 0.0;
};

inline const char* figuresFile() { return VISUALLOC_REPO_ROOT "/doc/figures.yaml"; }

// The seed the simulated runs use.
inline int figuresSeed() {
  const char* s = std::getenv("VISUALLOC_FIGURES_SEED");
  return s && *s ? std::atoi(s) : 3;
}

inline bool measuringFigures() {
  const char* out = std::getenv("VISUALLOC_FIGURES_OUT");
  return out && *out;
}

// doc/figures.yaml's figures, by key (read once).
inline const std::map<std::string, Claim>& claims() {
  static const std::map<std::string, Claim> table = [] {
    std::map<std::string, Claim> t;
    const YAML::Node root = YAML::LoadFile(figuresFile());
    for (const auto& kv : root["figures"]) {
      Claim c;
      c.min = kv.second["min"].as<double>();
      c.max = kv.second["max"].as<double>();
      t[kv.first.as<std::string>()] = c;
    }
    return t;
  }();
  return table;
}

// The claims are measured by the benchmark's build (gcc, Release); the
// sanitizer step (clang, -O2 with ASan/UBSan, scripts/test) rounds
// differently, and a small figure (0.004 deg) may move by more than its band
// there: it runs the same assertions on the user-facing bounds, not the
// figures' bands, which the normal step checks.
#if defined(__SANITIZE_ADDRESS__)
#define VISUALLOC_FIGURES_UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define VISUALLOC_FIGURES_UNDER_SANITIZER 1
#endif
#endif

inline void checkFigure(const std::string& key, double measured, Band band) {
  std::printf("figure %s = %.6g\n", key.c_str(), measured);
#ifdef VISUALLOC_FIGURES_UNDER_SANITIZER
  if (!measuringFigures()) {
    std::printf("  (not held to doc/figures.yaml under the sanitizers: the normal build checks it)\n");
    return;
  }
#endif
  if (measuringFigures()) {
    std::ofstream(std::getenv("VISUALLOC_FIGURES_OUT"), std::ios::app) << key << " " << measured << "\n";
    return;
  }
  std::map<std::string, Claim>::const_iterator it;
  try {
    it = claims().find(key);
  } catch (const std::exception& e) {
    ADD_FAILURE() << figuresFile() << ": " << e.what();
    return;
  }
  if (it == claims().end()) {
    ADD_FAILURE() << "figure " << key << " is not in " << figuresFile() << ": run scripts/benchmark";
    return;
  }
  const Claim& c = it->second;
  double lo = 0.0, hi = 0.0;
  switch (band) {
    case Band::kError:
    case Band::kRatio: lo = c.min / 1.3; hi = c.max * 1.3; break;
    case Band::kRecovery: lo = c.min / 2.0; hi = c.max * 2.0; break;
    case Band::kFraction: lo = c.min - 0.02; hi = c.max + 0.02; break;
    case Band::kCount: lo = c.min - 1e-9; hi = c.max + 1e-9; break;
  }
  EXPECT_LE(measured, hi) << key << ": doc/figures.yaml (the README) claims " << c.min << " to " << c.max
                          << "; the code now gives " << measured << ", above the band's " << hi
                          << ": a regression, or re-run scripts/benchmark";
  EXPECT_GE(measured, lo) << key << ": doc/figures.yaml (the README) claims " << c.min << " to " << c.max
                          << "; the code now gives " << measured << ", below the band's " << lo
                          << ": the claim is stale, re-run scripts/benchmark";
}

}  // namespace visualloc::testing
