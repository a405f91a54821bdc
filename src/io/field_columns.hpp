#pragma once
// Particle fields as columns of rows, the form snapshots and checkpoints
// hold them in: which columns there are, their names, types, descriptions and
// units all come from the field table (core/fields.hpp).
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/fields.hpp"
#include "core/particles.hpp"

namespace kilonova {

using ColumnValues =
    std::variant<std::vector<double>, std::vector<float>, std::vector<std::uint64_t>,
                 std::vector<std::uint32_t>, std::vector<std::uint8_t>>;

// One dataset: `width` values per row, row after row.
struct FieldColumn {
  std::string name, description;
  std::array<float, 3> unit_exponents{};  // of mass, length, time
  std::size_t width = 1;
  ColumnValues values;

  std::size_t value_count() const {
    return std::visit([](const auto& v) { return v.size(); }, values);
  }
  template <class T>
  std::vector<T>& as() {
    return std::get<std::vector<T>>(values);
  }
  template <class T>
  const std::vector<T>& as() const {
    return std::get<std::vector<T>>(values);
  }
};

// The empty values of a field's element type.
inline ColumnValues empty_values(FieldType type) {
  switch (type) {
    case FieldType::f64:
      return std::vector<double>{};
    case FieldType::f32:
      return std::vector<float>{};
    case FieldType::u64:
      return std::vector<std::uint64_t>{};
    case FieldType::u32:
      return std::vector<std::uint32_t>{};
    case FieldType::u8:
      return std::vector<std::uint8_t>{};
  }
  throw std::logic_error("field type without values");
}

// An empty column for `field`, vectors `vector_width` wide.
inline FieldColumn empty_column(const FieldInfo& field, std::size_t vector_width) {
  return {std::string(field.name), std::string(field.description), field.unit_exponents,
          field.shape == FieldShape::vector ? vector_width : 1, empty_values(field.type)};
}

// The column named `name`, or nullptr.
inline FieldColumn* find_column(std::vector<FieldColumn>& columns, const std::string& name) {
  for (FieldColumn& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}
inline const FieldColumn* find_column(const std::vector<FieldColumn>& columns,
                                      const std::string& name) {
  for (const FieldColumn& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

// Rows of a table of columns (the first column's; 0 without columns).
inline std::size_t column_rows(const std::vector<FieldColumn>& columns) {
  return columns.empty() ? 0 : columns.front().value_count() / columns.front().width;
}

// The fields of `group` that `p` stores, for its real particles (ghosts and
// halo copies left out) in slot order; vectors `vector_width` >= D wide,
// padded with zeros (snapshots are N x 3 whatever the dimension).
template <int D>
std::vector<FieldColumn> field_columns(const Particles<D>& p, unsigned group,
                                       std::size_t vector_width = D) {
  std::vector<FieldColumn> columns;
  p.for_each_field([&](const auto& field, const FieldInfo& info) {
    if (!info.in(group)) return;
    FieldColumn column = empty_column(info, vector_width);
    std::visit(
        [&](auto& out) {
          using Out = typename std::decay_t<decltype(out)>::value_type;
          for (std::size_t a = 0; a < p.size(); ++a) {
            if (p.is_ghost(a)) continue;
            if constexpr (std::is_same_v<std::decay_t<decltype(field[a])>, Vec<D>>) {
              for (std::size_t i = 0; i < vector_width; ++i)
                out.push_back(i < D ? field[a][i] : 0.0);
            } else {
              out.push_back(static_cast<Out>(field[a]));
            }
          }
        },
        column.values);
    columns.push_back(std::move(column));
  });
  return columns;
}

// Particles holding `rows` rows of the columns (D-wide vectors), as real
// particles of a store of `stored` field groups; every stored field of `group` must be
// among the columns, with its type and width.
template <int D>
Particles<D> particles_from_columns(const std::vector<FieldColumn>& columns, std::size_t rows,
                                    unsigned stored, unsigned group) {
  Particles<D> p;
  p.stored = stored;
  p.resize(rows);
  p.for_each_field([&](auto& field, const FieldInfo& info) {
    if (!info.in(group)) return;
    const FieldColumn* column = find_column(columns, std::string(info.name));
    if (!column || column->width != info.width(D) || column->value_count() != rows * column->width)
      throw std::logic_error("particle columns lack " + std::string(info.name));
    using Value = std::decay_t<decltype(field[0])>;
    if constexpr (std::is_same_v<Value, Vec<D>>) {
      const auto& values = column->as<double>();
      for (std::size_t a = 0; a < rows; ++a)
        for (int i = 0; i < D; ++i) field[a][i] = values[a * D + static_cast<std::size_t>(i)];
    } else {
      const auto& values = column->as<Value>();
      for (std::size_t a = 0; a < rows; ++a) field[a] = values[a];
    }
  });
  return p;
}

}  // namespace kilonova
