#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "core/error.hpp"
#include "core/params.hpp"
#include "io/hdf5_file.hpp"
#include "io/snapshot.hpp"

namespace kilonova {

namespace {

constexpr const char* format_name = "kilonova checkpoint";
constexpr int format_version = 2;  // 2: columns of the field table, Scheme

using hdf5::create_group, hdf5::read_attribute, hdf5::read_string_attribute, hdf5::RowBlock,
    hdf5::Rows, hdf5::write_attribute, hdf5::write_string_attribute;

template <class T>
void write_array(hid_t group, const char* name, const std::vector<T>& values, hsize_t columns,
                 const Rows& rows) {
  H5Dclose(hdf5::create_dataset(group, name, values, columns, rows));
}

void write_run_state(hid_t file, const RunState& r) {
  hid_t group = create_group(file, "/RunState");
  write_attribute(group, "Time", r.time);
  write_attribute(group, "Step", r.step);
  write_attribute(group, "SnapshotCount", r.snapshot_count);
  write_attribute(group, "NextOutput", r.next_output);
  write_attribute(group, "InitialConserved", r.initial_conserved.data(),
                  r.initial_conserved.size());
  write_attribute(group, "ParticleUpdates", r.particle_updates);
  write_attribute(group, "HIterations", r.h_iterations);
  write_attribute(group, "WokenByLimiter", r.woken_by_limiter);
  write_attribute(group, "OutgrownNeighbourLists", r.outgrown_neighbour_lists);
  write_attribute(group, "LastForceCount", r.last_force_count);
  write_attribute(group, "UpdatesSinceSort", r.updates_since_sort);
  write_attribute(group, "EosClampedEvaluations", static_cast<long>(r.eos_clamped_evaluations));
  write_attribute(group, "ConservedLogBytes", r.conserved_log_bytes);
  write_attribute(group, "Outflow", r.outflow.data(), r.outflow.size());
  write_attribute(group, "BlockIntervalStart", r.block_interval_start);
  write_attribute(group, "BlockTick", r.block_tick);
  H5Gclose(group);
}

RunState read_run_state(hid_t file) {
  hid_t group = hdf5::check_id(H5Gopen2(file, "/RunState", H5P_DEFAULT), "/RunState");
  RunState r;
  try {
    r.time = read_attribute<double>(group, "Time");
    r.step = read_attribute<long>(group, "Step");
    r.snapshot_count = read_attribute<long>(group, "SnapshotCount");
    r.next_output = read_attribute<long>(group, "NextOutput");
    const auto initial =
        hdf5::read_attribute_array<double>(group, "InitialConserved", r.initial_conserved.size());
    std::copy(initial.begin(), initial.end(), r.initial_conserved.begin());
    r.particle_updates = read_attribute<double>(group, "ParticleUpdates");
    r.h_iterations = read_attribute<double>(group, "HIterations");
    r.woken_by_limiter = read_attribute<long>(group, "WokenByLimiter");
    r.outgrown_neighbour_lists = read_attribute<double>(group, "OutgrownNeighbourLists");
    r.last_force_count = read_attribute<std::uint64_t>(group, "LastForceCount");
    r.updates_since_sort = read_attribute<double>(group, "UpdatesSinceSort");
    r.eos_clamped_evaluations = read_attribute<long>(group, "EosClampedEvaluations");
    r.conserved_log_bytes = read_attribute<std::uint64_t>(group, "ConservedLogBytes");
    const auto outflow = hdf5::read_attribute_array<double>(group, "Outflow", r.outflow.size());
    std::copy(outflow.begin(), outflow.end(), r.outflow.begin());
    r.block_interval_start = read_attribute<double>(group, "BlockIntervalStart");
    r.block_tick = read_attribute<std::uint64_t>(group, "BlockTick");
  } catch (...) {
    H5Gclose(group);
    throw;
  }
  H5Gclose(group);
  return r;
}

// The checkpoint columns of a store of `field_groups` in a `dimension`-D run, empty.
std::vector<FieldColumn> expected_columns(unsigned field_groups, int dimension) {
  std::vector<FieldColumn> columns;
  for (std::size_t k = 0; k < particle_field_count; ++k) {
    const FieldInfo& field = particle_field(k);
    if (field.in(field_group::checkpoint) && field.in(field_groups))
      columns.push_back(empty_column(field, field.width(dimension)));
  }
  return columns;
}

// Throws std::logic_error unless the particle columns are those of the
// scheme, each with one row per particle.
void check_columns(const Checkpoint& c) {
  const std::vector<FieldColumn> expected = expected_columns(c.field_groups, c.dimension);
  if (c.particles.size() != expected.size())
    throw std::logic_error("checkpoint: the particle columns are not those of the scheme");
  const std::size_t n = c.particle_count();
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const FieldColumn &have = c.particles[k], &want = expected[k];
    if (have.name != want.name || have.width != want.width ||
        have.values.index() != want.values.index())
      throw std::logic_error("checkpoint: column " + have.name + " is not the scheme's " +
                             want.name);
    if (have.value_count() != n * have.width)
      throw std::logic_error("checkpoint: " + have.name + " has the wrong length");
  }
}

void write_particles(hid_t file, const std::vector<FieldColumn>& columns, const Rows& rows) {
  hid_t group = create_group(file, "/Particles");
  for (const FieldColumn& c : columns)
    std::visit(
        [&](const auto& values) { write_array(group, c.name.c_str(), values, c.width, rows); },
        c.values);
  H5Gclose(group);
}

std::vector<FieldColumn> read_particles(hid_t file, unsigned field_groups, int dimension,
                                        const RowBlock& rows) {
  hid_t group = hdf5::check_id(H5Gopen2(file, "/Particles", H5P_DEFAULT), "/Particles");
  std::vector<FieldColumn> columns = expected_columns(field_groups, dimension);
  try {
    for (FieldColumn& c : columns)
      std::visit(
          [&](auto& values) {
            using T = typename std::decay_t<decltype(values)>::value_type;
            values = hdf5::read_dataset<T>(group, c.name.c_str(), rows, c.width);
          },
          c.values);
  } catch (...) {
    H5Gclose(group);
    throw;
  }
  H5Gclose(group);
  return columns;
}

// Everything but the particle rows, and of those part `part` of `parts`.
Checkpoint read_open_checkpoint(hid_t file, int part, int parts) {
  Checkpoint c;
  hid_t header = hdf5::check_id(H5Gopen2(file, "/Header", H5P_DEFAULT), "/Header");
  std::uint64_t count = 0;
  try {
    if (read_string_attribute(header, "Format") != format_name)
      throw std::runtime_error("not a kilonova checkpoint");
    const int version = read_attribute<int>(header, "FormatVersion");
    if (version != format_version)
      throw std::runtime_error(fmt::format("checkpoint format version {} (this build reads {})",
                                           version, format_version));
    c.code_version = read_string_attribute(header, "CodeVersion");
    c.code_commit = read_string_attribute(header, "CodeCommit");
    c.dimension = read_attribute<int>(header, "Dimension");
    c.kernel_name = read_string_attribute(header, "KernelName");
    c.time_steps = read_string_attribute(header, "TimeSteps");
    c.scheme = read_string_attribute(header, "Scheme");
    c.run_identifier = read_string_attribute(header, "RunIdentifier");
    c.field_groups = read_attribute<unsigned>(header, "FieldGroups");
    count = read_attribute<std::uint64_t>(header, "ParticleCount");
  } catch (...) {
    H5Gclose(header);
    throw;
  }
  H5Gclose(header);
  if (c.dimension < 1 || c.dimension > 3) throw std::runtime_error("bad Dimension");
  c.run = read_run_state(file);
  hid_t parameters = hdf5::check_id(H5Gopen2(file, "/Parameters", H5P_DEFAULT), "/Parameters");
  try {
    c.parameters = hdf5::read_string_attributes(parameters);
  } catch (...) {
    H5Gclose(parameters);
    throw;
  }
  H5Gclose(parameters);
  const RowBlock rows = hdf5::even_share(count, part, parts);
  if (!(c.field_groups & field_group::every_scheme)) throw std::runtime_error("bad FieldGroups");
  c.particles = read_particles(file, c.field_groups, c.dimension, rows);
  return c;
}

// This process's part of the checkpoint: it reads alone, without MPI-IO.
Checkpoint read_checkpoint_part(const std::string& path, int part, int parts) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError(fmt::format("{}: checkpoint file not found", path));
  const hdf5::QuietErrors quiet;
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw InputError(fmt::format("{}: not a readable HDF5 checkpoint", path));
  try {
    Checkpoint c = read_open_checkpoint(file, part, parts);
    H5Fclose(file);
    return c;
  } catch (const std::runtime_error& e) {
    H5Fclose(file);
    throw InputError(fmt::format("{}: unusable checkpoint ({})", path, e.what()));
  }
}

// Numbers compare by value ("0.2" and "2e-1" are the same time), other
// parameters by their text.
bool same_parameter_value(const std::string& a, const std::string& b) {
  if (a == b) return true;
  char* end_a = nullptr;
  char* end_b = nullptr;
  const double x = std::strtod(a.c_str(), &end_a);
  const double y = std::strtod(b.c_str(), &end_b);
  return !a.empty() && !b.empty() && *end_a == '\0' && *end_b == '\0' && x == y;
}

}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& c, const Communicator& comm) {
  // A rank's bad input fails every rank before the first collective HDF5 call.
  hdf5::on_every_rank(comm, [&] { check_columns(c); });
  const RowBlock rows = hdf5::row_block(c.particle_count(), comm);
  hdf5::AtomicFile file(path, comm);
  hid_t header = create_group(file.id(), "/Header");
  write_string_attribute(header, "Format", format_name);
  write_attribute(header, "FormatVersion", format_version);
  write_string_attribute(header, "CodeVersion", c.code_version);
  write_string_attribute(header, "CodeCommit", c.code_commit);
  write_attribute(header, "Dimension", c.dimension);
  write_string_attribute(header, "KernelName", c.kernel_name);
  write_string_attribute(header, "TimeSteps", c.time_steps);
  write_string_attribute(header, "Scheme", c.scheme);
  write_string_attribute(header, "RunIdentifier", c.run_identifier);
  write_attribute(header, "FieldGroups", c.field_groups);
  write_attribute(header, "ParticleCount", rows.total);
  H5Gclose(header);
  write_run_state(file.id(), c.run);
  hid_t parameters = create_group(file.id(), "/Parameters");
  for (const auto& [name, value] : c.parameters)
    write_string_attribute(parameters, name.c_str(), value);
  H5Gclose(parameters);
  write_particles(file.id(), c.particles, {rows, file.transfer()});
  file.commit(true);
}

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint) {
  write_checkpoint(path, checkpoint, Communicator::single());
}

Checkpoint read_checkpoint(const std::string& path, const Communicator& comm) {
  Checkpoint c;
  // Each rank reads its part alone; a file one rank cannot read is the same
  // InputError on every rank.
  hdf5::on_every_rank<InputError>(
      comm, [&] { c = read_checkpoint_part(path, comm.rank(), comm.size()); });
  return c;
}

Checkpoint read_checkpoint(const std::string& path) {
  return read_checkpoint(path, Communicator::single());
}

bool may_differ_on_restart(const std::string& section_key) {
  static const char* const allowed[] = {"Output:directory",
                                        "Output:overwrite",
                                        "Output:status_every",
                                        "Output:checkpoint_wall_interval",
                                        "TimeIntegration:stop_after_steps",
                                        "TimeIntegration:max_steps"};
  for (const char* key : allowed)
    if (section_key == key) return true;
  return false;
}

void check_checkpoint_matches(const Checkpoint& c, const std::string& path,
                              const Parameters& params) {
  const auto mismatch = [&](const std::string& what) {
    throw InputError(
        fmt::format("{}: checkpoint {} does not match: {}; a restart may change only {}",
                    params.file(), path, what,
                    "Output:directory, Output:overwrite, Output:status_every, "
                    "Output:checkpoint_wall_interval, "
                    "TimeIntegration:stop_after_steps and TimeIntegration:max_steps"));
  };
  if (c.dimension != params.integer("Problem", "dimension"))
    mismatch(fmt::format("it is of a {}D run, the file asks for {}D", c.dimension,
                         params.integer("Problem", "dimension")));
  if (c.kernel_name != params.string("SPH", "kernel"))
    mismatch(fmt::format("it was run with kernel {}, the file asks for {}", c.kernel_name,
                         params.string("SPH", "kernel")));
  const std::map<std::string, std::string> stored(c.parameters.begin(), c.parameters.end());
  std::map<std::string, std::string> given;
  for (const auto& [key, value] : params.flattened()) given[key] = value;
  for (const auto& [key, value] : given) {
    if (may_differ_on_restart(key)) continue;
    const auto it = stored.find(key);
    if (it == stored.end())
      mismatch(fmt::format("{} = {} is not among its parameters", key, value));
    if (!same_parameter_value(it->second, value))
      mismatch(fmt::format("{} was {}, now {}", key, it->second, value));
  }
  for (const auto& [key, value] : stored)
    if (!may_differ_on_restart(key) && !given.count(key))
      mismatch(fmt::format("it has {} = {}, which this run does not know", key, value));
}

void prepare_conserved_log_for_restart(const std::string& log_path,
                                       const std::string& checkpoint_path, const RunState& run) {
  namespace fs = std::filesystem;
  const fs::path source = fs::path(checkpoint_path).parent_path() / "conserved.csv";
  const auto fail = [&](const std::string& why) {
    throw InputError(
        fmt::format("{}: {}; a restart continues the conserved-quantity log of the "
                    "run up to the checkpoint's step {}",
                    source.string(), why, run.step));
  };
  std::error_code error;
  const auto size = fs::file_size(source, error);
  if (error) fail("cannot read it");
  if (size < run.conserved_log_bytes)
    fail(fmt::format("it has {} bytes, the checkpoint was written at {}", size,
                     run.conserved_log_bytes));
  std::string prefix(run.conserved_log_bytes, '\0');
  {
    std::ifstream in(source, std::ios::binary);
    if (!in.read(prefix.data(), static_cast<std::streamsize>(prefix.size())))
      fail("cannot read it");
  }
  // Its last row must be that of the checkpoint's step.
  const auto last_row_start =
      prefix.size() < 2 ? std::string::npos : prefix.rfind('\n', prefix.size() - 2);
  const std::string step_field = std::to_string(run.step) + ",";
  if (prefix.empty() || prefix.back() != '\n' || last_row_start == std::string::npos ||
      prefix.compare(last_row_start + 1, step_field.size(), step_field) != 0)
    fail("its rows do not end with that step at the length the checkpoint recorded");
  if (fs::exists(log_path) && fs::equivalent(source, log_path))
    fs::resize_file(log_path, run.conserved_log_bytes);
  else
    write_text_file_atomically(log_path, prefix);
}

}  // namespace kilonova
