#pragma once
/// @file
/// @brief `measure_mapping`: the errors (`MappingErrors`) of any invertible mapping between two
/// arms on a set of aligned pairs, in the observation's normalised units.
#include <armxfer/core/error.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/kinematics/angles.hpp>
#include <armxfer/transfer/aligned.hpp>
#include <armxfer/transfer/alignment.hpp>
#include <armxfer/transfer/arm_mapping.hpp>
#include <armxfer/transfer/mapping/config.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <concepts>

namespace armxfer {


/// A mapping whose inverses can be measured: an `ArmMapping` with `unmap_joints(q_src)` (`T_s^-1`)
/// and `unmap_action(a_dst, q_src)` (`T_a^-1`). Both `Mapping` and `AnalyticMapping` model it.
template <class Map>
concept InvertibleArmMapping =
    ArmMapping<Map> && requires(const Map& m, const Vector<typename Map::Scalar, Map::source_arm::dof>& q_src,
                                const Vector<typename Map::Scalar, Map::target_arm::dof>& a_dst) {
      { m.unmap_joints(q_src) } -> std::convertible_to<Vector<typename Map::Scalar, Map::target_arm::dof>>;
      { m.unmap_action(a_dst, q_src) } -> std::convertible_to<Vector<typename Map::Scalar, Map::source_arm::dof>>;
    };

/// The errors of any invertible mapping `map` on the pairs `pairs` of dataset `d`, with the arms
/// `src` and `dst` for the kinematic errors (see `MappingErrors`). Throws
/// `std::invalid_argument` naming a pair index outside the dataset.
template <InvertibleArmMapping Map, int N, int M, class S>
  requires(Map::source_arm::dof == N && Map::target_arm::dof == M)
MappingErrors measure_mapping(const Map& map, const AlignedDataset<N, M, S>& d, const IndexPairs& pairs,
                              const typename Map::source_arm& src, const typename Map::target_arm& dst) {
  using Scalar = typename Map::Scalar;
  MappingErrors e;
  e.pairs = static_cast<Index>(pairs.size());
  if (pairs.empty()) return e;
  double jp = 0, jip = 0, ap = 0, jcd = 0, jcs = 0, acs = 0, acd = 0, ee = 0, ee_max = 0, disp = 0;
  Index na = 0;
  const Scalar pi = pi_v<Scalar>, inv_rs = Scalar(1) / src.reach(), inv_rd = Scalar(1) / dst.reach();
  for (const IndexPair& p : pairs) {
    require(p.src >= 0 && p.src < d.size() && p.dst >= 0 && p.dst < d.size(), "measure_mapping: pair", concat(p.src, ",", p.dst),
            concat("indices must be in [0, ", d.size(), ")"));
    const Vector<Scalar, N> s = d.src_joints(p.src).template cast<Scalar>();
    const Vector<Scalar, M> sd = d.dst_joints(p.dst).template cast<Scalar>();
    const Vector<Scalar, N> ts = map.map_joints(sd);
    const Vector<Scalar, M> tsi = map.unmap_joints(s);
    jp += wrap_joints(Vector<Scalar, N>(ts - s)).norm();
    jip += wrap_joints(Vector<Scalar, M>(tsi - sd)).norm();
    jcd += wrap_joints(Vector<Scalar, M>(map.unmap_joints(ts) - sd)).norm();
    jcs += wrap_joints(Vector<Scalar, N>(map.map_joints(tsi) - s)).norm();
    const double err = (src.end_effector(ts * pi) * inv_rs - dst.end_effector(sd * pi) * inv_rd).norm();
    ee += err;
    ee_max = std::max(ee_max, err);
    if (!d.src_done[p.src] && !d.dst_done[p.dst]) {
      ++na;
      const Vector<Scalar, N> a = d.src_act.col(p.src).template cast<Scalar>();
      const Vector<Scalar, M> ad = d.dst_act.col(p.dst).template cast<Scalar>();
      const Vector<Scalar, M> ta = map.map_action(a, sd);
      ap += (ta - ad).norm();
      acs += (map.unmap_action(ta, s) - a).norm();
      acd += (map.map_action(map.unmap_action(ad, s), sd) - ad).norm();
      disp += (dst.jacobian(sd * pi) * ta * inv_rd - src.jacobian(ts * pi) * a * inv_rs).norm();
    }
  }
  const double n = double(pairs.size());
  e.action_pairs = na;
  e.joint_pair_error = jp / n;
  e.joint_inverse_pair_error = jip / n;
  e.joint_cycle_error_dst = jcd / n;
  e.joint_cycle_error_src = jcs / n;
  e.ee_error_mean = ee / n;
  e.ee_error_max = ee_max;
  if (na > 0) {
    e.action_pair_error = ap / double(na);
    e.action_cycle_error_src = acs / double(na);
    e.action_cycle_error_dst = acd / double(na);
    e.ee_displacement_error_mean = disp / double(na);
  }
  return e;
}

}  // namespace armxfer
