#include "transfer_test_support.hpp"

#include <armxfer/env/scripted.hpp>
#include <armxfer/io/binary.hpp>
#include <armxfer/transfer/aligned.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

#include <catch2/catch.hpp>
#include <cstdint>
#include <fstream>
#include <sstream>

using namespace armxfer;

using Arm2 = PlanarArm<2>;
using Arm3 = PlanarArm<3>;
using Reach2 = Env<Arm2, Task<Reach>>;
using Reach3 = Env<Arm3, Task<Reach>>;

namespace {

AlignedDataset<2, 3> record_scripted(int episodes, std::uint64_t seed) {
  ScriptedReach<Arm2> p2;
  ScriptedReach<Arm3> p3;
  return record_aligned(p2, p3, Reach2{}, Reach3{}, episodes, seed);
}

using io_test::slurp;

void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

}  // namespace

TEST_CASE("record_aligned: both arms get the same episode seeds, targets and start end-effector point",
          "[transfer][aligned]") {
  const auto d = record_scripted(30, 4);
  REQUIRE(d.episodes() == 30);
  d.validate();
  for (Index e = 0; e < d.episodes(); ++e) {
    const auto [b, en] = d.episode_range(e);
    CHECK(d.seeds[std::size_t(e)] == AlignedRecorder<Arm2, Arm3>::episode_seed(4, e));
    // Same start end effector.
    CHECK((d.src_ee.col(b) - d.dst_ee.col(b)).norm() < 1e-5f);
    // Same target: ee + R * (target - ee) / R, for both arms, at every sample.
    for (Index i = b; i < en; ++i) {
      const Vector<float, 2> ts = d.src_ee.col(i) + d.src_obs.col(i).tail<2>();
      const Vector<float, 2> td = d.dst_ee.col(i) + d.dst_obs.col(i).tail<2>();
      CHECK((ts - d.targets.col(e)).norm() < 1e-5f);
      CHECK((td - d.targets.col(e)).norm() < 1e-5f);
    }
    // The recorded targets are the environments' own.
    Reach3 env3;
    env3.reset(d.seeds[std::size_t(e)]);
    CHECK((env3.target() - d.targets.col(e)).norm() < 1e-6f);
  }
}

TEST_CASE("record_aligned: steps are synchronised and a finished arm stays frozen at its final state",
          "[transfer][aligned]") {
  const auto d = record_scripted(40, 9);
  int unequal = 0;
  for (Index e = 0; e < d.episodes(); ++e) {
    const auto [b, en] = d.episode_range(e);
    const int ls = d.src_steps[e], ld = d.dst_steps[e];
    CHECK(en - b == std::max(ls, ld) + 1);
    unequal += ls != ld;
    CHECK(d.src_success[e] == 1);
    CHECK(d.dst_success[e] == 1);
    for (Index i = b; i < en; ++i) {
      CHECK(d.step[i] == i - b);
      CHECK(d.episode[i] == e);
      CHECK(d.src_done[i] == (i - b >= ls ? 1 : 0));
      CHECK(d.dst_done[i] == (i - b >= ld ? 1 : 0));
      if (d.src_done[i]) {
        CHECK(d.src_act.col(i).isZero(0));
        CHECK(d.src_obs.col(i) == d.src_obs.col(b + ls));  // frozen: the final observation repeats
      }
      if (d.dst_done[i]) CHECK(d.dst_act.col(i).isZero(0));
      CHECK(d.src_act.col(i).cwiseAbs().maxCoeff() <= 1.0f);
      CHECK(d.dst_act.col(i).cwiseAbs().maxCoeff() <= 1.0f);
    }
    CHECK(d.src_done[en - 1] == 1);
    CHECK(d.dst_done[en - 1] == 1);
  }
  CHECK(unequal > 0);  // the arms take different numbers of steps: the freezing rule is exercised

  // The recording is the plain rollout of each policy: replay episode 3 of the source arm.
  const auto [b, en] = d.episode_range(3);
  Reach2 env;
  ScriptedReach<Arm2> p;
  auto obs = env.reset(d.seeds[3]);
  for (Index i = b; i < b + d.src_steps[3]; ++i) {
    REQUIRE(obs == d.src_obs.col(i));
    const auto a = p.act(obs);
    CHECK(a == d.src_act.col(i));
    CHECK((env.end_effector() - d.src_ee.col(i)).norm() < 1e-7f);
    obs = env.step(a).observation;
  }
  static_cast<void>(en);
}

TEST_CASE("record_aligned takes any PolicyFor the environment, e.g. a Transferred policy", "[transfer][aligned]") {
  ScriptedReach<Arm2> p2;
  auto t = make_transferred<Reach3>(ScriptedReach<Arm2>{}, AnalyticMapping<Arm2, Arm3>{});
  AlignedRecorder<Arm2, Arm3> rec(Reach2{}, Reach3{});
  const auto d = rec.record(p2, t, 5, 2);
  CHECK(d.episodes() == 5);
  d.validate();
  CHECK_THROWS_WITH(rec.record(p2, t, 0, 2), Catch::Contains("episodes"));
}

TEST_CASE("AlignedDataset files: round trip, and refusals naming the problem", "[transfer][aligned][io]") {
  transfer_test::TempDir dir;
  const auto d = record_scripted(6, 1);
  const auto path = dir / "pairs.bin";
  save_dataset(d, path);
  const auto back = load_dataset<2, 3>(path);
  CHECK(back.src_obs == d.src_obs);
  CHECK(back.dst_act == d.dst_act);
  CHECK(back.dst_ee == d.dst_ee);
  CHECK((back.src_done == d.src_done).all());
  CHECK(back.offsets == d.offsets);
  CHECK(back.seeds == d.seeds);
  CHECK(back.targets == d.targets);
  CHECK(back.dst_links == d.dst_links);
  CHECK(peek_container_header(path).shape_tag == "src_dof=2 dst_dof=3 src_obs=4 dst_obs=5 scalar=float32");

  // Recorded for other arms.
  CHECK_THROWS_AS((load_dataset<2, 4>(path)), FormatError);
  CHECK_THROWS_WITH((load_dataset<2, 4>(path)),
                    Catch::Contains("recorded for other arms") && Catch::Contains("dst_dof=3 in the file, expected dst_dof=4") &&
                        Catch::Contains("dst_obs=5 in the file, expected dst_obs=6"));
  CHECK_THROWS_WITH((load_dataset<3, 2>(path)), Catch::Contains("src_dof=2 in the file, expected src_dof=3"));
  CHECK_THROWS_WITH((load_dataset<2, 3, double>(path)), Catch::Contains("scalar=float32 in the file, expected scalar=float64"));

  const std::string bytes = slurp(path);
  // Truncated.
  write_bytes(dir / "short.bin", bytes.substr(0, bytes.size() / 2));
  CHECK_THROWS_WITH((load_dataset<2, 3>(dir / "short.bin")), Catch::Contains("truncated"));
  // Corrupt: one flipped payload byte.
  std::string bad = bytes;
  bad[bad.size() / 2] = char(bad[bad.size() / 2] ^ 0x20);
  write_bytes(dir / "bad.bin", bad);
  CHECK_THROWS_WITH((load_dataset<2, 3>(dir / "bad.bin")), Catch::Contains("checksum"));
  // Not an armxfer file; another kind.
  write_bytes(dir / "text.bin", "hello, world");
  CHECK_THROWS_WITH((load_dataset<2, 3>(dir / "text.bin")), Catch::Contains("bad magic"));
  save_container(dir / "other.bin", "mapping", "src_dof=2 dst_dof=3 hidden=64 scalar=float32", Bytes{});
  CHECK_THROWS_WITH((load_dataset<2, 3>(dir / "other.bin")), Catch::Contains("kind is mapping, expected aligned-dataset"));
  // A well-formed container whose payload is inconsistent.
  ByteWriter w;
  w.write_matrix(d.src_obs);
  save_container(dir / "partial.bin", aligned_dataset_kind, dataset_shape_tag<2, 3>(), w.bytes());
  CHECK_THROWS_WITH((load_dataset<2, 3>(dir / "partial.bin")), Catch::Contains("partial.bin") && Catch::Contains("truncated"));
  AlignedDataset<2, 3> broken = d;
  broken.offsets.back() -= 1;
  CHECK_THROWS_WITH(save_dataset(broken, dir / "x.bin"), Catch::Contains("offsets"));
  CHECK_THROWS_AS((load_dataset<2, 3>(dir / "missing.bin")), IoError);
}

TEST_CASE("export_csv writes one row per sample with named columns", "[transfer][aligned][io]") {
  transfer_test::TempDir dir;
  const auto d = record_scripted(3, 5);
  export_csv(d, dir / "pairs.csv");
  const std::string text = slurp(dir / "pairs.csv");
  std::istringstream in(text);
  std::string header;
  std::getline(in, header);
  CHECK(header ==
        "episode,step,src_done,dst_done,src_obs0,src_obs1,src_obs2,src_obs3,src_act0,src_act1,dst_obs0,dst_obs1,dst_obs2,"
        "dst_obs3,dst_obs4,dst_act0,dst_act1,dst_act2,src_ee_x,src_ee_y,dst_ee_x,dst_ee_y");
  Index rows = 0;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) ++rows;
  CHECK(rows == d.size());
}
