#pragma once
/// @file
/// @brief Shape tags of armxfer containers: `load_checked_container` reads a file and refuses one
/// of another kind or shape, naming each `key=value` of the tag that differs.
#include <armxfer/core/error.hpp>
#include <armxfer/io/binary/container.hpp>
#include <armxfer/io/binary/files.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace armxfer::detail {

/// `key=value` tokens of a shape tag, in order.
inline std::vector<std::pair<std::string, std::string>> split_shape_tag(std::string_view tag) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t i = 0;
  while (i < tag.size()) {
    while (i < tag.size() && tag[i] == ' ') ++i;
    std::size_t j = i;
    while (j < tag.size() && tag[j] != ' ') ++j;
    if (j > i) {
      const std::string_view tok = tag.substr(i, j - i);
      const std::size_t eq = tok.find('=');
      out.emplace_back(std::string(tok.substr(0, eq)),
                       eq == std::string_view::npos ? std::string() : std::string(tok.substr(eq + 1)));
    }
    i = j;
  }
  return out;
}

/// "dst_dof=4 in the file, expected dst_dof=3; ..." for every key whose value differs.
inline std::string shape_tag_differences(std::string_view in_file, std::string_view expected) {
  const auto a = split_shape_tag(in_file), b = split_shape_tag(expected);
  std::string out;
  auto add = [&](const std::string& s) {
    if (!out.empty()) out += "; ";
    out += s;
  };
  // Plain references, not structured bindings: clang before 16 cannot capture those in a lambda.
  for (const auto& entry : b) {
    const std::string &k = entry.first, &v = entry.second;
    const auto it = std::find_if(a.begin(), a.end(), [&](const auto& p) { return p.first == k; });
    if (it == a.end()) add(concat(k, " missing in the file, expected ", k, "=", v));
    else if (it->second != v) add(concat(k, "=", it->second, " in the file, expected ", k, "=", v));
  }
  for (const auto& entry : a) {
    const std::string &k = entry.first, &v = entry.second;
    if (std::none_of(b.begin(), b.end(), [&](const auto& p) { return p.first == k; }))
      add(concat(k, "=", v, " in the file is not expected"));
  }
  return out;
}

/// Reads and fully checks the container at `path` (kind, then shape tag, naming each size that
/// differs) and returns its payload. `what` names the content in the mismatch message.
inline Bytes load_checked_container(const std::filesystem::path& path, std::string_view kind,
                                    std::string_view shape_tag, std::string_view what) {
  const Bytes file = read_file_bytes(path);
  const ContainerView view = decode_container_any(file, path.string());
  if (view.header.kind != kind)
    throw FormatError(concat(path.string(), ": kind is ", view.header.kind, ", expected ", kind));
  if (view.header.shape_tag != shape_tag)
    throw FormatError(concat(path.string(), ": shape mismatch: ", what, " for other arms: ",
                             shape_tag_differences(view.header.shape_tag, shape_tag), " (file written for \"",
                             view.header.shape_tag, "\", expected \"", shape_tag, "\")"));
  return Bytes(view.payload.begin(), view.payload.end());
}

/// Name of a scalar type in shape tags (`float32`, `float64`).
template <class Scalar>
std::string scalar_tag() {
  return scalar_code_name(scalar_code<Scalar>());
}

}  // namespace armxfer::detail
