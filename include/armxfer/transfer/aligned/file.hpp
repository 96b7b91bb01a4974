#pragma once
/// @file
/// @brief The aligned dataset's file: `save_dataset`, `load_dataset`, and `export_csv` for Python.
///
/// `save_dataset` writes an armxfer container (see io/binary.hpp) of kind `aligned-dataset` whose
/// shape tag names both arms' sizes and the scalar type, e.g.
/// `src_dof=2 dst_dof=3 src_obs=4 dst_obs=5 scalar=float32`; `load_dataset<N, M>` refuses a file
/// recorded for other arms (naming each size that differs), of another kind, truncated, with a
/// bad checksum, or whose payload is inconsistent, with a `FormatError`.
#include <armxfer/core/error.hpp>
#include <armxfer/io/binary.hpp>
#include <armxfer/io/binary/shape_tag.hpp>
#include <armxfer/io/csv.hpp>
#include <armxfer/transfer/aligned/dataset.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace armxfer {

namespace detail {
/// Calls `f(name, field)` for each stored field of `d`, in file order.
template <class Dataset, class F>
void for_each_dataset_field(Dataset& d, F&& f) {
  f("src_obs", d.src_obs);
  f("src_act", d.src_act);
  f("dst_obs", d.dst_obs);
  f("dst_act", d.dst_act);
  f("src_ee", d.src_ee);
  f("dst_ee", d.dst_ee);
  f("step", d.step);
  f("episode", d.episode);
  f("src_done", d.src_done);
  f("dst_done", d.dst_done);
  f("offsets", d.offsets);
  f("seeds", d.seeds);
  f("targets", d.targets);
  f("src_steps", d.src_steps);
  f("dst_steps", d.dst_steps);
  f("src_success", d.src_success);
  f("dst_success", d.dst_success);
  f("src_links", d.src_links);
  f("dst_links", d.dst_links);
}
}  // namespace detail

/// The container kind of an aligned dataset file.
inline constexpr std::string_view aligned_dataset_kind = "aligned-dataset";

/// The shape tag of an `AlignedDataset<N, M, Scalar>` file, e.g.
/// `src_dof=2 dst_dof=3 src_obs=4 dst_obs=5 scalar=float32`.
template <int N, int M, class Scalar = float>
std::string dataset_shape_tag() {
  using D = AlignedDataset<N, M, Scalar>;
  return concat("src_dof=", N, " dst_dof=", M, " src_obs=", D::src_obs_dim, " dst_obs=", D::dst_obs_dim,
                " scalar=", detail::scalar_tag<Scalar>());
}

/// Writes `d` to `path` atomically as a container of kind `aligned-dataset` (shape tag
/// `dataset_shape_tag<N, M, Scalar>()`); throws `std::invalid_argument` when `d` is inconsistent
/// and `IoError` when the file cannot be written.
template <int N, int M, class Scalar>
void save_dataset(const AlignedDataset<N, M, Scalar>& d, const std::filesystem::path& path) {
  d.validate();
  ByteWriter w;
  detail::for_each_dataset_field(d, [&w](std::string_view, const auto& field) {
    if constexpr (requires { field.data(); field.rows(); }) w.write_matrix(field);
    else w.write_vector(field);
  });
  save_container(path, aligned_dataset_kind, dataset_shape_tag<N, M, Scalar>(), w.bytes());
}

/// Reads an `AlignedDataset<N, M, Scalar>` written by `save_dataset`. Throws `IoError` when the
/// file cannot be read, and `FormatError` when it is refused: not an armxfer file, another format
/// version, truncated, corrupt (checksum, or an inconsistent payload), another kind, or recorded
/// for other arms (the message names each size that differs, e.g. `dst_dof=4 in the file,
/// expected dst_dof=3`).
template <int N, int M, class Scalar = float>
AlignedDataset<N, M, Scalar> load_dataset(const std::filesystem::path& path) {
  const Bytes payload =
      detail::load_checked_container(path, aligned_dataset_kind, dataset_shape_tag<N, M, Scalar>(), "aligned dataset recorded");
  AlignedDataset<N, M, Scalar> d;
  try {
    ByteReader r(payload);
    detail::for_each_dataset_field(d, [&r](std::string_view name, auto& field) {
      if constexpr (requires { field.data(); field.rows(); }) r.read_matrix(field, name);
      else field = r.template read_vector<typename std::decay_t<decltype(field)>::value_type>(name);
    });
    r.expect_end("the aligned dataset");
  } catch (const FormatError& e) {
    throw FormatError(concat(path.string(), ": ", e.what()));
  }
  const std::string why = d.inconsistency();
  if (!why.empty()) throw FormatError(concat(path.string(), ": corrupt data: ", why));
  return d;
}

/// Writes `d` as CSV for Python users, one row per sample, columns:
/// `episode, step, src_done, dst_done, src_obs0..src_obs{N+1}, src_act0..src_act{N-1},
/// dst_obs0..dst_obs{M+1}, dst_act0..dst_act{M-1}, src_ee_x, src_ee_y, dst_ee_x, dst_ee_y`
/// (units as in `AlignedDataset`). Written atomically; throws `IoError` on failure.
template <int N, int M, class Scalar>
void export_csv(const AlignedDataset<N, M, Scalar>& d, const std::filesystem::path& path) {
  using D = AlignedDataset<N, M, Scalar>;
  std::vector<std::string> cols{"episode", "step", "src_done", "dst_done"};
  for (int j = 0; j < D::src_obs_dim; ++j) cols.push_back(concat("src_obs", j));
  for (int j = 0; j < N; ++j) cols.push_back(concat("src_act", j));
  for (int j = 0; j < D::dst_obs_dim; ++j) cols.push_back(concat("dst_obs", j));
  for (int j = 0; j < M; ++j) cols.push_back(concat("dst_act", j));
  for (const char* c : {"src_ee_x", "src_ee_y", "dst_ee_x", "dst_ee_y"}) cols.emplace_back(c);
  CsvWriter csv(cols);
  std::vector<double> row(cols.size());
  for (Index i = 0; i < d.size(); ++i) {
    std::size_t k = 0;
    row[k++] = d.episode[i];
    row[k++] = d.step[i];
    row[k++] = d.src_done[i];
    row[k++] = d.dst_done[i];
    for (int j = 0; j < D::src_obs_dim; ++j) row[k++] = d.src_obs(j, i);
    for (int j = 0; j < N; ++j) row[k++] = d.src_act(j, i);
    for (int j = 0; j < D::dst_obs_dim; ++j) row[k++] = d.dst_obs(j, i);
    for (int j = 0; j < M; ++j) row[k++] = d.dst_act(j, i);
    row[k++] = d.src_ee(0, i);
    row[k++] = d.src_ee(1, i);
    row[k++] = d.dst_ee(0, i);
    row[k++] = d.dst_ee(1, i);
    csv.row(row);
  }
  csv.save(path);
}

}  // namespace armxfer
