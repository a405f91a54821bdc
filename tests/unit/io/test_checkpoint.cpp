// Checkpoints: every field of the real particles and of the run state comes
// back bit for bit, ghosts are left out, a write never leaves a partial file
// under the final name, bad files and mismatching parameter files are
// InputErrors, and the conserved-quantity log is cut back to the checkpoint.
#include "io/checkpoint.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "app/configuration.hpp"
#include "core/error.hpp"
#include "core/params.hpp"
#include "io/hdf5_file.hpp"

#include "../temp_dir.hpp"
#include "../test_helpers.hpp"

namespace kilonova {
namespace {

namespace fs = std::filesystem;
using kilonova::testing::input_error;
using kilonova::testing::TempDir;

// Random values in every field (so that a swapped or dropped field shows),
// with a mirror ghost in every third slot.
Particles<2> random_particles(std::size_t n) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> real(-3.0, 3.0);
  Particles<2> p;
  p.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    for (int i = 0; i < 2; ++i) p.x[s][i] = real(random), p.v[s][i] = real(random);
    for (int i = 0; i < 2; ++i) p.a[s][i] = real(random);
    for (auto* field : {&p.m, &p.rho, &p.u, &p.du, &p.P, &p.cs, &p.h, &p.omega, &p.vsig, &p.divv})
      (*field)[s] = real(random);
    p.id[s] = random();
    p.frozen[s] = s % 5 == 0;
    p.bin[s] = static_cast<std::uint8_t>(random() % 30);
    p.step_begin[s] = random(), p.step_length[s] = random();
    p.ghost_flip[s] = s % 3 == 2 ? 1 : 0;
    p.ghost_source[s] = static_cast<std::uint32_t>(s % 3 == 2 ? s - 1 : 0);
  }
  return p;
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

Checkpoint sample_checkpoint(const Particles<2>& p) {
  Checkpoint c;
  c.code_version = "0.1.0", c.code_commit = "abc123-dirty";
  c.dimension = 2, c.kernel_name = "wendland_c4";
  c.parameters = {{"Problem:type", "sod"}, {"Output:times", "[0.05, 0.1]"}};
  c.particles = checkpoint_particles(p);
  RunState& r = c.run;
  r.time = 0.1234567890123, r.step = 4321, r.snapshot_count = 3, r.next_output = 2;
  r.initial_conserved = {1.0, -1e-17, 2e-300, 0.0, 5.5, 1.0 / 3.0, 2.0 / 7.0};
  r.particle_updates = 1e9 + 1, r.h_iterations = 12345.5;
  r.woken_by_limiter = 99, r.last_force_count = 1000, r.updates_since_sort = 3.5;
  r.outgrown_neighbour_lists = 7.0;
  r.eos_clamped_evaluations = 1234567890123, r.conserved_log_bytes = 98765;
  r.block_interval_start = 0.05000000000000001, r.block_tick = (std::uint64_t{1} << 62) + 3;
  return c;
}

TEST(Checkpoint, RoundTripKeepsEveryFieldOfTheRealParticlesBitForBit) {
  TempDir dir;
  const Particles<2> p = random_particles(30);
  const std::string path = dir.path("checkpoint.hdf5");
  write_checkpoint(path, sample_checkpoint(p));
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  const Checkpoint c = read_checkpoint(path);
  const Particles<2> q = restored_particles<2>(c.particles);
  ASSERT_EQ(q.size(), 20u);  // the 10 ghosts are not stored
  std::size_t k = 0;
  for (std::size_t s = 0; s < p.size(); ++s) {
    if (p.is_ghost(s)) continue;
    SCOPED_TRACE(s);
    for (int i = 0; i < 2; ++i) {
      EXPECT_TRUE(same_bits(q.x[k][i], p.x[s][i]));
      EXPECT_TRUE(same_bits(q.v[k][i], p.v[s][i]));
      EXPECT_TRUE(same_bits(q.a[k][i], p.a[s][i]));
    }
    for (auto field : {&Particles<2>::m, &Particles<2>::rho, &Particles<2>::u, &Particles<2>::du,
                       &Particles<2>::P, &Particles<2>::cs, &Particles<2>::h, &Particles<2>::omega,
                       &Particles<2>::vsig, &Particles<2>::divv})
      EXPECT_TRUE(same_bits((q.*field)[k], (p.*field)[s]));
    EXPECT_EQ(q.id[k], p.id[s]);
    EXPECT_EQ(q.frozen[k], p.frozen[s]);
    EXPECT_EQ(q.bin[k], p.bin[s]);
    EXPECT_EQ(q.step_begin[k], p.step_begin[s]);
    EXPECT_EQ(q.step_length[k], p.step_length[s]);
    EXPECT_EQ(q.ghost_flip[k], 0);
    ++k;
  }
}

TEST(Checkpoint, RoundTripKeepsTheRunStateAndHeader) {
  TempDir dir;
  const Checkpoint written = sample_checkpoint(random_particles(4));
  write_checkpoint(dir.path("c.hdf5"), written);
  const Checkpoint c = read_checkpoint(dir.path("c.hdf5"));
  EXPECT_EQ(c.code_version, "0.1.0");
  EXPECT_EQ(c.code_commit, "abc123-dirty");
  EXPECT_EQ(c.dimension, 2);
  EXPECT_EQ(c.kernel_name, "wendland_c4");
  EXPECT_EQ(c.time_steps, "global");
  const RunState &r = c.run, &w = written.run;
  EXPECT_TRUE(same_bits(r.time, w.time));
  EXPECT_EQ(r.step, w.step);
  EXPECT_EQ(r.snapshot_count, w.snapshot_count);
  EXPECT_EQ(r.next_output, w.next_output);
  for (std::size_t i = 0; i < w.initial_conserved.size(); ++i)
    EXPECT_TRUE(same_bits(r.initial_conserved[i], w.initial_conserved[i])) << i;
  EXPECT_TRUE(same_bits(r.particle_updates, w.particle_updates));
  EXPECT_TRUE(same_bits(r.h_iterations, w.h_iterations));
  EXPECT_EQ(r.woken_by_limiter, w.woken_by_limiter);
  EXPECT_EQ(r.outgrown_neighbour_lists, w.outgrown_neighbour_lists);
  EXPECT_EQ(r.last_force_count, w.last_force_count);
  EXPECT_TRUE(same_bits(r.updates_since_sort, w.updates_since_sort));
  EXPECT_EQ(r.eos_clamped_evaluations, w.eos_clamped_evaluations);
  EXPECT_EQ(r.conserved_log_bytes, w.conserved_log_bytes);
  EXPECT_TRUE(same_bits(r.block_interval_start, w.block_interval_start));
  EXPECT_EQ(r.block_tick, w.block_tick);
  EXPECT_TRUE(c.tree_keys.empty());
  const std::map<std::string, std::string> parameters(c.parameters.begin(), c.parameters.end());
  EXPECT_EQ(parameters.size(), 2u);
  EXPECT_EQ(parameters.at("Problem:type"), "sod");
  EXPECT_EQ(parameters.at("Output:times"), "[0.05, 0.1]");
}

TEST(Checkpoint, TreeKeysComeBackWhenStored) {
  TempDir dir;
  Checkpoint written = sample_checkpoint(random_particles(3));  // 2 real particles
  written.tree_keys = {std::uint64_t{1} << 63, 12345};
  write_checkpoint(dir.path("c.hdf5"), written);
  EXPECT_EQ(read_checkpoint(dir.path("c.hdf5")).tree_keys, written.tree_keys);
}

TEST(Checkpoint, ArraysOfTheWrongLengthAreRefusedBeforeAFileIsCreated) {
  TempDir dir;
  const std::string path = dir.path("c.hdf5");
  Checkpoint keys = sample_checkpoint(random_particles(3));  // 2 real particles
  keys.tree_keys = {1};
  EXPECT_THROW(write_checkpoint(path, keys), std::logic_error);
  Checkpoint positions = sample_checkpoint(random_particles(3));
  positions.particles.x.pop_back();
  EXPECT_THROW(write_checkpoint(path, positions), std::logic_error);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(Checkpoint, OneRankReadsTheWholeFile) {
  TempDir dir;
  Checkpoint written = sample_checkpoint(random_particles(12));
  written.tree_keys.assign(written.particles.size(), 5);
  write_checkpoint(dir.path("c.hdf5"), written, Communicator::single());
  const Checkpoint c = read_checkpoint(dir.path("c.hdf5"), Communicator::single());
  EXPECT_EQ(c.particles.x, written.particles.x);
  EXPECT_EQ(c.particles.id, written.particles.id);
  EXPECT_EQ(c.tree_keys, written.tree_keys);
  EXPECT_EQ(c.parameters, read_checkpoint(dir.path("c.hdf5")).parameters);
}

TEST(Checkpoint, FailedWriteKeepsThePreviousCheckpoint) {
  TempDir dir;
  const std::string path = dir.path("checkpoint.hdf5");
  write_checkpoint(path, sample_checkpoint(random_particles(6)));
  // A dataset name clash makes the second write fail half-way.
  Checkpoint bad = sample_checkpoint(random_particles(9));
  bad.parameters.push_back(bad.parameters.front());
  {
    const hdf5::QuietErrors quiet;  // HDF5 would print its error stack
    EXPECT_THROW(write_checkpoint(path, bad), std::runtime_error);
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_EQ(read_checkpoint(path).particles.size(), 4u);
}

TEST(Checkpoint, MissingOrCorruptFilesAreInputErrorsNamingTheFile) {
  TempDir dir;
  EXPECT_NE(input_error([&] { read_checkpoint(dir.path("none.hdf5")); }).find("none.hdf5: "),
            std::string::npos);
  const std::string text = dir.write("text.hdf5", "not an HDF5 file\n");
  EXPECT_NE(input_error([&] { read_checkpoint(text); }).find("text.hdf5: "), std::string::npos);

  const std::string good = dir.path("good.hdf5");
  write_checkpoint(good, sample_checkpoint(random_particles(300)));
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::size_t keep : {bytes.size() / 2, bytes.size() - 100, std::size_t{800}}) {
    SCOPED_TRACE(keep);
    const std::string cut = dir.write("cut.hdf5", bytes.substr(0, keep));
    const std::string message = input_error([&] { read_checkpoint(cut); });
    EXPECT_NE(message.find("cut.hdf5: "), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// Parameters of a small Sod tube, with overrides.
Parameters sod_parameters(const TempDir& dir, const std::vector<std::string>& overrides) {
  const std::string file = dir.write("sod.yaml",
                                     "Problem:\n  type: sod\n  dimension: 1\n  resolution: 100\n"
                                     "TimeIntegration:\n  end_time: 0.2\n"
                                     "Output:\n  directory: out\n");
  return load_parameters(file, overrides);
}

Checkpoint checkpoint_of(const Parameters& params) {
  Checkpoint c;
  c.dimension = 1, c.kernel_name = params.string("SPH", "kernel");
  c.parameters = params.flattened();
  return c;
}

TEST(Checkpoint, RestartMayChangeOutputPlacesAndStopsButNotThePhysics) {
  TempDir dir;
  const Checkpoint c = checkpoint_of(sod_parameters(dir, {}));
  EXPECT_NO_THROW(check_checkpoint_matches(
      c, "c.hdf5",
      sod_parameters(dir, {"Output:directory=elsewhere", "Output:status_every=7",
                           "Output:checkpoint_wall_interval=5",
                           "TimeIntegration:stop_after_steps=3", "TimeIntegration:max_steps=9"})));
  // A number given in another spelling is the same parameter.
  EXPECT_NO_THROW(check_checkpoint_matches(c, "c.hdf5",
                                           sod_parameters(dir, {"TimeIntegration:end_time=2e-1"})));
  for (const std::string change :
       {"Problem:resolution=101", "TimeIntegration:end_time=0.3", "SPH:alpha=0.5",
        "Output:times=[0.1]", "TimeIntegration:cfl=0.2", "EOS:gamma=1.67"}) {
    SCOPED_TRACE(change);
    const std::string key = change.substr(0, change.find('='));
    const std::string message =
        input_error([&] { check_checkpoint_matches(c, "c.hdf5", sod_parameters(dir, {change})); });
    EXPECT_NE(message.find(key), std::string::npos) << message;
    EXPECT_NE(message.find("sod.yaml: checkpoint c.hdf5 does not match"), std::string::npos)
        << message;
  }
  Checkpoint other_dimension = c;
  other_dimension.dimension = 2;
  EXPECT_NE(input_error([&] {
              check_checkpoint_matches(other_dimension, "c.hdf5", sod_parameters(dir, {}));
            }).find("2D run"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              check_checkpoint_matches(c, "c.hdf5", sod_parameters(dir, {"SPH:kernel=M6"}));
            }).find("kernel M4"),
            std::string::npos);
}

TEST(Checkpoint, ConservedLogIsCutBackToTheCheckpointStep) {
  TempDir dir;
  const std::string header = "step,time\n", upto = header + "0,0\n1,0.1\n";
  const std::string log = dir.write("conserved.csv", upto + "2,0.2\n3,0.3\n");
  RunState run;
  run.step = 1, run.conserved_log_bytes = upto.size();
  const std::string checkpoint = dir.path("checkpoint.hdf5");
  prepare_conserved_log_for_restart(log, checkpoint, run);
  std::ifstream in(log);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()),
            upto);

  // Another output directory gets a copy; the original stays as it is.
  fs::create_directories(dir.path("new"));
  dir.write("conserved.csv", upto + "2,0.2\n");
  prepare_conserved_log_for_restart(dir.path("new/conserved.csv"), checkpoint, run);
  std::ifstream copy(dir.path("new/conserved.csv"));
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(copy)), std::istreambuf_iterator<char>()),
            upto);
  EXPECT_EQ(fs::file_size(log), upto.size() + 6);

  // A log that ends before the checkpoint, or whose rows do not end at its step.
  run.conserved_log_bytes = upto.size() + 100;
  EXPECT_NE(input_error([&] {
              prepare_conserved_log_for_restart(log, checkpoint, run);
            }).find("conserved.csv: "),
            std::string::npos);
  run.conserved_log_bytes = upto.size(), run.step = 2;
  EXPECT_NE(
      input_error([&] { prepare_conserved_log_for_restart(log, checkpoint, run); }).find("step 2"),
      std::string::npos);
  fs::remove(log);
  EXPECT_NE(input_error([&] {
              prepare_conserved_log_for_restart(log, checkpoint, run);
            }).find("cannot read"),
            std::string::npos);
}

}  // namespace
}  // namespace kilonova
