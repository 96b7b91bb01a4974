#pragma once
/// @file
/// @brief The file format of a learned `Mapping`: `Mapping::save` and `Mapping::load` (a checksummed
/// container of kind `mapping`: the configuration as key/value text, both arms' link lengths, the
/// four networks' parameters).
#include <armxfer/transfer/mapping/model.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>

namespace armxfer {

template <class SrcArm, class DstArm, int Hidden>
void Mapping<SrcArm, DstArm, Hidden>::save(const std::filesystem::path& path) const {
  ByteWriter w;
  const KeyValues kv = to_key_values(config_);
  w.write(static_cast<std::uint64_t>(kv.size()));
  for (const auto& [k, v] : kv) w.write_string(k).write_string(v);
  Vector<Scalar, src_dof> ls;
  Vector<Scalar, dst_dof> ld;
  for (int i = 0; i < src_dof; ++i) ls[i] = src_.length(i);
  for (int i = 0; i < dst_dof; ++i) ld[i] = dst_.length(i);
  w.write_matrix(ls).write_matrix(ld);
  w.write_matrix(ts_.params()).write_matrix(tsi_.params()).write_matrix(ta_.params()).write_matrix(tai_.params());
  save_container(path, file_kind, shape_tag(), w.bytes());
}

template <class SrcArm, class DstArm, int Hidden>
Mapping<SrcArm, DstArm, Hidden> Mapping<SrcArm, DstArm, Hidden>::load(const std::filesystem::path& path) {
  const Bytes payload = detail::load_checked_container(path, file_kind, shape_tag(), "mapping written");
  try {
    ByteReader r(payload);
    const auto count = r.read<std::uint64_t>("config entry count");
    if (count > 1024) throw FormatError(concat("corrupt data: ", count, " config entries"));
    KeyValues kv;
    for (std::uint64_t i = 0; i < count; ++i) {
      std::string k = r.read_string("config key");
      std::string v = r.read_string("config value");
      kv.emplace_back(std::move(k), std::move(v));
    }
    Config cfg;
    try {
      from_key_values(cfg, kv);
      cfg.validate();
    } catch (const std::invalid_argument& e) {
      throw FormatError(concat("corrupt data: config: ", e.what()));
    }
    const auto ls = r.read_matrix<Vector<Scalar, src_dof>>("source link lengths");
    const auto ld = r.read_matrix<Vector<Scalar, dst_dof>>("target link lengths");
    if (!ls.allFinite() || !ld.allFinite() || (ls.array() <= Scalar(0)).any() || (ld.array() <= Scalar(0)).any())
      throw FormatError("corrupt data: link lengths must be finite and > 0");
    std::array<Scalar, src_dof> as;
    std::array<Scalar, dst_dof> ad;
    for (int i = 0; i < src_dof; ++i) as[std::size_t(i)] = ls[i];
    for (int i = 0; i < dst_dof; ++i) ad[std::size_t(i)] = ld[i];
    Mapping m(SrcArm(as), DstArm(ad), cfg);
    read_params(r, m.ts_, "T_s parameters");
    read_params(r, m.tsi_, "T_s^-1 parameters");
    read_params(r, m.ta_, "T_a parameters");
    read_params(r, m.tai_, "T_a^-1 parameters");
    r.expect_end("the mapping");
    return m;
  } catch (const FormatError& e) {
    throw FormatError(concat(path.string(), ": ", e.what()));
  }
}

}  // namespace armxfer
