// Run settings: the snapshot times read_output_config builds (sorted, ending
// at end_time, interval times merged with given ones, times outside
// (start, end] rejected), and read_time_config's check of end_time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/params.hpp"
#include "driver/run_config.hpp"

#include "../temp_dir.hpp"

namespace kilonova {
namespace {

namespace fs = std::filesystem;

using kilonova::testing::TempDir;

// Parameters of the TimeIntegration and Output sections only.
Parameters run_parameters(const std::string& time_section, const std::string& output_section,
                          std::string* file_out = nullptr) {
  TempDir dir;
  const std::string file =
      dir.write("run.yaml", "TimeIntegration:\n" + time_section + "Output:\n" + output_section);
  if (file_out) *file_out = file;
  ParameterSchema schema;
  declare_run_parameters(schema);
  return Parameters::validate(RawParameters::load(file, {}), schema);
}

std::vector<double> snapshot_times(const std::string& time_section,
                                   const std::string& output_section) {
  const Parameters p = run_parameters(time_section, output_section);
  return read_output_config(p, read_time_config(p)).times;
}

// Exact comparison after checking the expected times within rounding.
void expect_times(const std::vector<double>& got, const std::vector<double>& expected) {
  ASSERT_EQ(got.size(), expected.size()) << ::testing::PrintToString(got);
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_NEAR(got[i], expected[i], 1e-12 * std::max(1.0, std::abs(expected[i])))
        << "time " << i << " of " << ::testing::PrintToString(got);
}

TEST(RunConfig, OnlyTheEndByDefault) {
  const std::vector<double> t = snapshot_times("  end_time: 0.2\n", "  status_every: 3\n");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0], 0.2);
}

TEST(RunConfig, TimesSortedAndEndLast) {
  const std::vector<double> t =
      snapshot_times("  end_time: 2.0\n", "  times: [1.5, 0.25, 1.0, 0.5]\n");
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t, (std::vector<double>{0.25, 0.5, 1.0, 1.5, 2.0}));
}

TEST(RunConfig, EndTimeGivenAsATimeIsNotDuplicated) {
  const std::vector<double> t = snapshot_times("  end_time: 1.0\n", "  times: [1.0, 0.5]\n");
  EXPECT_EQ(t, (std::vector<double>{0.5, 1.0}));
}

TEST(RunConfig, RepeatedTimesAreMerged) {
  const std::vector<double> t = snapshot_times("  end_time: 1.0\n", "  times: [0.5, 0.5, 0.25]\n");
  EXPECT_EQ(t, (std::vector<double>{0.25, 0.5, 1.0}));
}

TEST(RunConfig, IntervalTimesAreAdded) {
  const std::vector<double> t = snapshot_times("  end_time: 1.0\n", "  interval: 0.25\n");
  expect_times(t, {0.25, 0.5, 0.75, 1.0});
  EXPECT_EQ(t.back(), 1.0);
}

TEST(RunConfig, IntervalThatDoesNotDivideTheSpan) {
  const std::vector<double> t = snapshot_times("  end_time: 1.0\n", "  interval: 0.3\n");
  expect_times(t, {0.3, 0.6, 0.9, 1.0});
}

TEST(RunConfig, IntervalCountsFromTheStartTime) {
  const std::vector<double> t =
      snapshot_times("  start_time: 1.0\n  end_time: 2.0\n", "  interval: 0.4\n");
  expect_times(t, {1.4, 1.8, 2.0});
}

// 0.1 * 3 = 0.30000000000000004: the last interval time coincides with the
// end within rounding, and the end time itself is kept.
TEST(RunConfig, IntervalEndingOnTheEndMergesWithIt) {
  const std::vector<double> t = snapshot_times("  end_time: 0.3\n", "  interval: 0.1\n");
  expect_times(t, {0.1, 0.2, 0.3});
  EXPECT_EQ(t.back(), 0.3);
  const std::vector<double> tenths = snapshot_times("  end_time: 1.0\n", "  interval: 0.1\n");
  ASSERT_EQ(tenths.size(), 10u);
  EXPECT_EQ(tenths.back(), 1.0);
}

TEST(RunConfig, IntervalAndTimesMergeCoincidentOnes) {
  const std::vector<double> t =
      snapshot_times("  end_time: 1.0\n", "  interval: 0.25\n  times: [0.6, 0.5, 0.75, 0.1]\n");
  expect_times(t, {0.1, 0.25, 0.5, 0.6, 0.75, 1.0});
  // 0.1 * 3 against a given 0.3: one snapshot.
  const std::vector<double> u =
      snapshot_times("  end_time: 0.5\n", "  interval: 0.1\n  times: [0.3]\n");
  expect_times(u, {0.1, 0.2, 0.3, 0.4, 0.5});
}

TEST(RunConfig, TimesAreStrictlyIncreasing) {
  const std::vector<double> t = snapshot_times("  start_time: 0.5\n  end_time: 3.0\n",
                                               "  interval: 0.7\n  times: [2.6, 0.9, 1.9, 3.0]\n");
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_LT(t[i - 1], t[i]);
  expect_times(t, {0.9, 1.2, 1.9, 2.6, 3.0});
  EXPECT_EQ(t.back(), 3.0);
}

std::string output_error(const std::string& time_section, const std::string& output_section,
                         std::string* file) {
  try {
    const Parameters p = run_parameters(time_section, output_section, file);
    read_output_config(p, read_time_config(p));
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << output_section;
  return {};
}

TEST(RunConfig, TimesOutsideTheRunAreRejected) {
  struct Case {
    std::string time, output;
  };
  const Case cases[] = {
      {"  end_time: 1.0\n", "  times: [0.5, 1.5]\n"},  // after the end
      {"  end_time: 1.0\n", "  times: [1.0000001]\n"},
      {"  end_time: 1.0\n", "  times: [0.0]\n"},                      // at the start
      {"  start_time: 0.5\n  end_time: 1.0\n", "  times: [0.5]\n"},   // at the start
      {"  start_time: 0.5\n  end_time: 1.0\n", "  times: [0.25]\n"},  // before the start
  };
  for (const Case& c : cases) {
    std::string file;
    const std::string message = output_error(c.time, c.output, &file);
    EXPECT_NE(message.find("Output:times"), std::string::npos) << message;
    EXPECT_NE(message.find(file), std::string::npos) << message;
  }
  // The edges that are inside: just after the start, and the end itself.
  expect_times(
      snapshot_times("  start_time: 0.5\n  end_time: 1.0\n", "  times: [0.5000001, 1.0]\n"),
      {0.5000001, 1.0});
}

TEST(RunConfig, IntervalIsCappedAtOneHundredThousandSnapshots) {
  const std::vector<double> t = snapshot_times("  end_time: 1.0\n", "  interval: 1e-5\n");
  EXPECT_EQ(t.size(), 100000u);
  EXPECT_EQ(t.back(), 1.0);
  std::string file;
  const std::string message = output_error("  end_time: 1.0\n", "  interval: 1e-6\n", &file);
  EXPECT_NE(message.find("Output:interval"), std::string::npos) << message;
  EXPECT_NE(message.find(file), std::string::npos) << message;
}

TEST(RunConfig, OutputSettingsAreRead) {
  const Parameters p = run_parameters("  end_time: 1.0\n",
                                      "  directory: out/x\n  write_initial: false\n"
                                      "  status_every: 7\n  interval: 0.5\n");
  const OutputConfig o = read_output_config(p, read_time_config(p));
  EXPECT_EQ(o.directory, "out/x");
  EXPECT_FALSE(o.write_initial);
  EXPECT_EQ(o.status_every, 7);
  EXPECT_EQ(o.interval, 0.5);
  expect_times(o.times, {0.5, 1.0});
}

TEST(RunConfig, TimeSettingsAreRead) {
  const Parameters p = run_parameters(
      "  start_time: 0.1\n  end_time: 0.4\n  cfl: 0.2\n  force_factor: 0.1\n  max_steps: 99\n",
      "  status_every: 1\n");
  const TimeConfig t = read_time_config(p);
  EXPECT_EQ(t.start_time, 0.1);
  EXPECT_EQ(t.end_time, 0.4);
  EXPECT_EQ(t.cfl, 0.2);
  EXPECT_EQ(t.force_factor, 0.1);
  EXPECT_EQ(t.max_steps, 99);
}

TEST(RunConfig, EndTimeMustFollowTheStart) {
  for (const std::string time :
       {"  start_time: 0.5\n  end_time: 0.5\n", "  start_time: 0.5\n  end_time: 0.25\n",
        "  end_time: 0\n", "  end_time: -1\n"}) {
    std::string file;
    const Parameters p = run_parameters(time, "  status_every: 1\n", &file);
    try {
      read_time_config(p);
      ADD_FAILURE() << "no InputError for " << time;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("TimeIntegration:end_time"), std::string::npos) << message;
      EXPECT_NE(message.find(file), std::string::npos) << message;
    }
  }
  const Parameters ok =
      run_parameters("  start_time: 0.5\n  end_time: 0.5000001\n", "  status_every: 1\n");
  EXPECT_EQ(read_time_config(ok).end_time, 0.5000001);
}

}  // namespace
}  // namespace kilonova
