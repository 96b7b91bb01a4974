// Tests for armxfer/io/binary.hpp: the byte encoding and its bounds checks, atomic writes, and
// every refusal of the container format.
#include <armxfer/io/binary.hpp>

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "io_test_support.hpp"
#include "temp_dir.hpp"

using armxfer::ByteReader;
using armxfer::Bytes;
using armxfer::ByteWriter;
using armxfer::FormatError;
using io_test::format_error_of;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

enum class Color : std::uint8_t { red = 1, green = 2 };


Bytes payload_bytes(std::size_t n) {
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = std::byte(static_cast<unsigned char>(i * 131 + 7));
  return b;
}

void write_raw(const std::filesystem::path& path, const Bytes& bytes) { armxfer::write_file_atomic(path, bytes); }

}  // namespace

TEST_CASE("binary: scalars round trip, little-endian", "[binary]") {
  ByteWriter w;
  w.write(std::uint32_t{0x01020304});
  w.write(true).write(false);
  w.write(std::int8_t{-5}).write(std::uint16_t{65535}).write(std::int32_t{-123456789});
  w.write(std::numeric_limits<std::int64_t>::min()).write(std::numeric_limits<std::uint64_t>::max());
  w.write(0.1f).write(-0.0).write(std::numeric_limits<double>::quiet_NaN()).write(std::numeric_limits<float>::infinity());
  w.write(Color::green);
  const Bytes& b = w.bytes();
  REQUIRE(b.size() >= 4);
  CHECK(b[0] == std::byte{0x04});
  CHECK(b[1] == std::byte{0x03});
  CHECK(b[2] == std::byte{0x02});
  CHECK(b[3] == std::byte{0x01});
  CHECK(w.size() == 4 + 2 + 1 + 2 + 4 + 8 + 8 + 4 + 8 + 8 + 4 + 1);

  ByteReader r(b);
  CHECK(r.read<std::uint32_t>() == 0x01020304u);
  CHECK(r.read<bool>());
  CHECK_FALSE(r.read<bool>());
  CHECK(r.read<std::int8_t>() == -5);
  CHECK(r.read<std::uint16_t>() == 65535);
  CHECK(r.read<std::int32_t>() == -123456789);
  CHECK(r.read<std::int64_t>() == std::numeric_limits<std::int64_t>::min());
  CHECK(r.read<std::uint64_t>() == std::numeric_limits<std::uint64_t>::max());
  CHECK(r.read<float>() == 0.1f);
  const double neg_zero = r.read<double>();
  CHECK(neg_zero == 0.0);
  CHECK(std::signbit(neg_zero));
  CHECK(std::isnan(r.read<double>()));
  CHECK(r.read<float>() == std::numeric_limits<float>::infinity());
  CHECK(r.read<Color>() == Color::green);
  CHECK(r.at_end());
  CHECK_NOTHROW(r.expect_end());
}

TEST_CASE("binary: strings and vectors round trip", "[binary]") {
  ByteWriter w;
  const std::string with_nul("a\0b", 3);
  w.write_string("").write_string("hello").write_string(with_nul);
  w.write_vector(std::vector<double>{1.5, -2.25, 1e-300});
  w.write_vector(std::vector<int>{});
  w.write_vector(std::vector<bool>{true, false, true});
  w.write_vector(std::vector<std::uint64_t>{0, ~0ull});
  ByteReader r(w.bytes());
  CHECK(r.read_string() == "");
  CHECK(r.read_string() == "hello");
  CHECK(r.read_string() == with_nul);
  CHECK(r.read_vector<double>() == std::vector<double>{1.5, -2.25, 1e-300});
  CHECK(r.read_vector<int>().empty());
  CHECK(r.read_vector<bool>() == std::vector<bool>{true, false, true});
  CHECK(r.read_vector<std::uint64_t>() == std::vector<std::uint64_t>{0, ~0ull});
  CHECK(r.at_end());
}

TEST_CASE("binary: Eigen matrices and arrays round trip, column-major on disk", "[binary]") {
  Eigen::Matrix<float, 3, 4> fixed;
  fixed.setRandom();
  Eigen::MatrixXd dynamic(5, 2);
  dynamic.setRandom();
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major(2, 3);
  row_major << 1, 2, 3, 4, 5, 6;
  Eigen::Array<int, 2, Eigen::Dynamic> ints(2, 3);
  ints << 1, -2, 3, -4, 5, -6;
  const Eigen::Vector3f vec(1.0f, 2.0f, 3.0f);
  const Eigen::MatrixXd empty(0, 3);

  ByteWriter w;
  w.write_matrix(fixed).write_matrix(dynamic).write_matrix(row_major).write_matrix(ints).write_matrix(vec);
  w.write_matrix(empty);
  w.write_matrix(dynamic.topRows(2) * 2.0);  // an expression is evaluated first
  w.write_matrix(row_major);                 // read back into a column-major matrix below

  ByteReader r(w.bytes());
  CHECK(r.read_matrix<Eigen::Matrix<float, 3, 4>>() == fixed);
  CHECK(r.read_matrix<Eigen::MatrixXd>() == dynamic);
  const auto rm = r.read_matrix<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>();
  CHECK(rm == row_major);
  CHECK((r.read_matrix<Eigen::Array<int, 2, Eigen::Dynamic>>() == ints).all());
  CHECK(r.read_matrix<Eigen::Vector3f>() == vec);
  const auto e = r.read_matrix<Eigen::MatrixXd>();
  CHECK(e.rows() == 0);
  CHECK(e.cols() == 3);
  CHECK(r.read_matrix<Eigen::MatrixXd>() == dynamic.topRows(2) * 2.0);
  const Eigen::MatrixXd cm = r.read_matrix<Eigen::MatrixXd>();
  CHECK(cm == row_major);
  CHECK(r.at_end());

  // Layout: type code, i64 rows, i64 cols, then column-major coefficients.
  ByteWriter one;
  one.write_matrix(row_major);
  ByteReader raw(one.bytes());
  CHECK(raw.read<std::uint8_t>() == 0x38);  // float64
  CHECK(raw.read<std::int64_t>() == 2);
  CHECK(raw.read<std::int64_t>() == 3);
  std::vector<double> order;
  while (!raw.at_end()) order.push_back(raw.read<double>());
  CHECK(order == std::vector<double>{1, 4, 2, 5, 3, 6});
}

TEST_CASE("binary: Rng state round trips", "[binary]") {
  armxfer::Rng rng(123);
  for (int i = 0; i < 10; ++i) (void)rng();
  ByteWriter w;
  w.write_rng(rng);
  armxfer::Rng expected = rng;
  (void)rng();  // the original moves on; the saved state must not
  ByteReader r(w.bytes());
  armxfer::Rng restored = r.read_rng();
  CHECK(restored == expected);
  for (int i = 0; i < 5; ++i) CHECK(restored() == expected());
  CHECK(r.at_end());
}

TEST_CASE("binary: reads past the end throw truncated", "[binary]") {
  ByteWriter w;
  w.write(std::uint16_t{7});
  {
    ByteReader r(w.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read<std::uint32_t>("the step count"); }),
               StartsWith("truncated: need 4 bytes for the step count at offset 0, only 2 left"));
  }
  ByteWriter s;
  s.write(std::uint64_t{10});
  s.write_bytes(payload_bytes(3));
  {
    ByteReader r(s.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read_string("the name"); }),
               StartsWith("truncated: need 10 bytes for the name"));
  }
  ByteWriter huge;
  huge.write(std::uint64_t{1} << 63);
  {
    ByteReader r(huge.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read_string(); }), StartsWith("truncated"));
  }
  ByteWriter m;
  m.write(std::uint8_t{0x38}).write(std::int64_t{1} << 40).write(std::int64_t{1} << 40);
  {
    ByteReader r(m.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read_matrix<Eigen::MatrixXd>("weights"); }),
               StartsWith("truncated: weights is 1099511627776x1099511627776"));
  }
  ByteWriter v;
  v.write(std::uint8_t{0x34}).write(std::uint64_t{1000}).write(1.0f);
  {
    ByteReader r(v.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read_vector<float>(); }), StartsWith("truncated"));
  }
  ByteWriter g;
  g.write_rng(armxfer::Rng(1));
  Bytes cut(g.bytes().begin(), g.bytes().end() - 1);
  {
    ByteReader r(cut);
    CHECK_THAT(format_error_of([&] { (void)r.read_rng(); }), StartsWith("truncated"));
  }
}

TEST_CASE("binary: type, shape and content mismatches are refused", "[binary]") {
  ByteWriter w;
  w.write_matrix(Eigen::Matrix<float, 3, 4>::Zero().eval());
  {
    ByteReader r(w.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read_matrix<Eigen::Matrix<double, 3, 4>>("policy"); }),
               Contains("type mismatch: policy holds float32 in the data, expected float64"));
  }
  {
    ByteReader r(w.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read_matrix<Eigen::Matrix<float, 4, 4>>("policy"); }),
               Contains("matrix shape mismatch: policy is 3x4 in the data, expected 4x4"));
  }
  {
    ByteReader r(w.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read_matrix<Eigen::Matrix<float, Eigen::Dynamic, 5>>(); }),
               Contains("matrix shape mismatch: matrix is 3x4 in the data, expected anyx5"));
  }
  {
    ByteReader r(w.bytes());
    CHECK_NOTHROW(r.read_matrix<Eigen::Matrix<float, Eigen::Dynamic, 4>>());
  }
  ByteWriter vec;
  vec.write_vector(std::vector<int>{1, 2});
  {
    ByteReader r(vec.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read_vector<unsigned>(); }),
               Contains("type mismatch: vector holds int32 in the data, expected uint32"));
  }
  ByteWriter b;
  b.write(std::uint8_t{2});
  {
    ByteReader r(b.bytes());
    CHECK_THAT(format_error_of([&] { (void)r.read<bool>("flag"); }), Contains("corrupt data: flag"));
  }
  {
    ByteReader r(vec.bytes());
    (void)r.read<std::uint8_t>();
    CHECK_THAT(format_error_of([&] { r.expect_end("the header"); }),
               Contains("trailing bytes: 16 unread bytes after the header"));
  }
}

TEST_CASE("binary: write_file_atomic replaces the file and leaves no temporary behind", "[binary][file]") {
  io_test::TempDir dir;
  const auto target = dir / "data.bin";
  armxfer::write_file_atomic(target, std::string_view("first version"));
  CHECK(armxfer::read_text_file(target) == "first version");
  armxfer::write_file_atomic(target, payload_bytes(100000));
  CHECK(armxfer::read_file_bytes(target) == payload_bytes(100000));
  armxfer::write_file_atomic(target, std::string_view(""));
  CHECK(armxfer::read_file_bytes(target).empty());
  CHECK(dir.entries() == std::vector<std::string>{"data.bin"});
}

TEST_CASE("binary: a failed atomic write throws and leaves the old file intact", "[binary][file]") {
  io_test::TempDir dir;
  const auto old_file = dir / "old.bin";
  armxfer::write_file_atomic(old_file, std::string_view("old content"));

  SECTION("the directory is missing") {
    const auto target = dir / "missing" / "old.bin";
    try {
      armxfer::write_file_atomic(target, std::string_view("new content"));
      FAIL("expected armxfer::IoError");
    } catch (const armxfer::IoError& e) {
      CHECK_THAT(e.what(), Contains("does not exist") && Contains("missing"));
    }
    CHECK_FALSE(std::filesystem::exists(dir / "missing"));
    CHECK(armxfer::read_text_file(old_file) == "old content");
    CHECK(dir.entries() == std::vector<std::string>{"old.bin"});
  }
  SECTION("the rename fails (the target is a non-empty directory)") {
    std::filesystem::create_directory(dir / "victim");
    armxfer::write_file_atomic(dir / "victim" / "inside.txt", std::string_view("kept"));
    CHECK_THROWS_WITH(armxfer::write_file_atomic(dir / "victim", std::string_view("new content")),
                      Contains("rename failed"));
    CHECK(armxfer::read_text_file(dir / "victim" / "inside.txt") == "kept");
    CHECK(dir.entries() == std::vector<std::string>{"old.bin", "victim"});  // no temporary left
  }
  SECTION("the directory is not writable") {
    // Root ignores permissions, so as root the write runs in a child process that has given them
    // up (uid and gid of nobody); its exit code reports the outcome.
    ::chmod(dir.path().c_str(), 0555);
    auto attempt = [&]() -> int {  // 0: refused with a message naming the file, 1: not refused, 2: other
      try {
        armxfer::write_file_atomic(old_file, std::string_view("new content"));
        return 1;
      } catch (const armxfer::IoError& e) {
        return std::string(e.what()).find(old_file.string()) != std::string::npos &&
                       std::string(e.what()).find("Permission denied") != std::string::npos
                   ? 0
                   : 2;
      } catch (...) {
        return 2;
      }
    };
    int outcome = -1;
    if (::geteuid() == 0) {
      const pid_t pid = ::fork();
      REQUIRE(pid >= 0);
      if (pid == 0) {
        if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
        ::_exit(attempt());
      }
      int status = 0;
      REQUIRE(::waitpid(pid, &status, 0) == pid);
      REQUIRE(WIFEXITED(status));
      outcome = WEXITSTATUS(status);
    } else {
      outcome = attempt();
    }
    ::chmod(dir.path().c_str(), 0755);
    INFO("outcome " << outcome << " (0: refused naming the file, 1: written, 2: another error, 3: setuid failed)");
    CHECK(outcome == 0);
    CHECK(armxfer::read_text_file(old_file) == "old content");
    CHECK(dir.entries() == std::vector<std::string>{"old.bin"});
  }
  CHECK_THROWS_AS(armxfer::read_file_bytes(dir / "nope.bin"), armxfer::IoError);
}

TEST_CASE("container: round trip and peek", "[container]") {
  io_test::TempDir dir;
  const auto path = dir / "policy.ckpt";
  ByteWriter payload;
  payload.write_string("weights").write_matrix(Eigen::Matrix<float, 4, 2>::Constant(0.25f).eval());
  armxfer::save_container(path, "ppo-checkpoint", "obs=4 act=2 policy=4-64-64-2", payload.bytes());
  CHECK(dir.entries() == std::vector<std::string>{"policy.ckpt"});

  const Bytes back = armxfer::load_container(path, "ppo-checkpoint", "obs=4 act=2 policy=4-64-64-2");
  CHECK(back == payload.bytes());
  ByteReader r(back);
  CHECK(r.read_string() == "weights");
  CHECK(r.read_matrix<Eigen::Matrix<float, 4, 2>>() == Eigen::Matrix<float, 4, 2>::Constant(0.25f));

  const armxfer::ContainerHeader h = armxfer::peek_container_header(path);
  CHECK(h.version == armxfer::container_format_version);
  CHECK(h.kind == "ppo-checkpoint");
  CHECK(h.shape_tag == "obs=4 act=2 policy=4-64-64-2");
  CHECK(h.payload_size == payload.size());

  // The documented layout: magic, version, kind, shape, length, payload, CRC-32 of all before it.
  const Bytes file = armxfer::read_file_bytes(path);
  REQUIRE(file.size() == 8 + 4 + 8 + 14 + 8 + 28 + 8 + payload.size() + 4);
  CHECK(std::memcmp(file.data(), "\x89" "ARMXFER", 8) == 0);
  ByteReader fr{std::span(file).subspan(8)};
  CHECK(fr.read<std::uint32_t>() == 1u);
  CHECK(fr.read_string() == "ppo-checkpoint");
  ByteReader tail{std::span(file).last(4)};
  CHECK(tail.read<std::uint32_t>() == armxfer::crc32(std::span(file).first(file.size() - 4)));

  armxfer::save_container(path, "mapping", "", {});
  CHECK(armxfer::load_container(path, "mapping", "").empty());
}

TEST_CASE("container: each refusal names the check that failed", "[container]") {
  io_test::TempDir dir;
  const auto path = dir / "file.bin";
  const std::string p = path.string();
  const Bytes good = armxfer::encode_container("ppo-checkpoint", "obs=4 act=2", payload_bytes(40));
  auto load = [&] { (void)armxfer::load_container(path, "ppo-checkpoint", "obs=4 act=2"); };

  SECTION("bad magic") {
    Bytes bad = good;
    bad[1] = std::byte{'B'};
    write_raw(path, bad);
    CHECK_THAT(format_error_of(load), StartsWith(p + ": ") && Contains("not an armxfer file (bad magic)"));
    const std::string text = "step,return\n1,2\n";
    write_raw(path, Bytes(reinterpret_cast<const std::byte*>(text.data()),
                          reinterpret_cast<const std::byte*>(text.data()) + text.size()));
    CHECK_THAT(format_error_of(load), Contains("not an armxfer file (bad magic)"));
    write_raw(path, Bytes{std::byte{'P'}, std::byte{'K'}});
    CHECK_THAT(format_error_of(load), Contains("not an armxfer file (bad magic)"));
  }
  SECTION("wrong version") {
    Bytes bad = good;
    bad[8] = std::byte{2};
    write_raw(path, bad);
    CHECK_THAT(format_error_of(load), StartsWith(p + ": ") && Contains("format version 2, this build reads 1"));
    CHECK_THAT(format_error_of([&] { (void)armxfer::peek_container_header(path); }),
               Contains("format version 2, this build reads 1"));
  }
  SECTION("wrong kind") {
    write_raw(path, good);
    CHECK_THAT(format_error_of([&] { (void)armxfer::load_container(path, "aligned-dataset", "obs=4 act=2"); }),
               StartsWith(p + ": ") && Contains("kind is ppo-checkpoint, expected aligned-dataset"));
  }
  SECTION("wrong shape tag") {
    write_raw(path, good);
    CHECK_THAT(format_error_of([&] { (void)armxfer::load_container(path, "ppo-checkpoint", "obs=6 act=3"); }),
               StartsWith(p + ": ") &&
                   Contains("shape mismatch: file was written for \"obs=4 act=2\", expected \"obs=6 act=3\""));
  }
  SECTION("truncated at every length, inside the header and inside the payload") {
    const std::size_t header = 8 + 4 + 8 + 14 + 8 + 11 + 8;
    for (const std::size_t n : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{10}, std::size_t{16},
                                std::size_t{25}, std::size_t{40}, header - 1}) {
      CAPTURE(n);
      write_raw(path, Bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
      CHECK_THAT(format_error_of(load), StartsWith(p + ": truncated"));
    }
    for (const std::size_t n : {header, header + 1, header + 39, header + 40, good.size() - 1}) {
      CAPTURE(n);
      write_raw(path, Bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
      CHECK_THAT(format_error_of(load),
                 StartsWith(p + ": truncated: header says 40 payload bytes, file has " + std::to_string(n - header)));
    }
    // In memory, every proper prefix of the file is refused as truncated.
    for (std::size_t n = 0; n < good.size(); ++n) {
      CAPTURE(n);
      const std::string msg = format_error_of(
          [&] { (void)armxfer::decode_container(std::span(good).first(n), "ppo-checkpoint", "obs=4 act=2"); });
      CHECK_THAT(msg, StartsWith("buffer: truncated"));
    }
  }
  SECTION("a flipped byte in the payload") {
    for (const std::size_t offset : {std::size_t{0}, std::size_t{17}, std::size_t{39}}) {
      CAPTURE(offset);
      Bytes bad = good;
      bad[good.size() - 4 - 40 + offset] ^= std::byte{0x10};
      write_raw(path, bad);
      CHECK_THAT(format_error_of(load), StartsWith(p + ": ") && Contains("checksum mismatch: file is corrupt"));
    }
    Bytes bad = good;
    bad.back() ^= std::byte{0x01};  // the checksum itself
    write_raw(path, bad);
    CHECK_THAT(format_error_of(load), Contains("checksum mismatch: file is corrupt"));
    Bytes in_kind = good;
    in_kind[8 + 4 + 8] ^= std::byte{0x01};  // a corrupt kind is reported as corruption, not as a kind
    write_raw(path, in_kind);
    CHECK_THAT(format_error_of(load), Contains("checksum mismatch: file is corrupt"));
  }
  SECTION("any flipped bit anywhere is refused") {
    for (std::size_t i = 0; i < good.size(); ++i) {
      for (const unsigned mask : {0x01u, 0x80u}) {
        CAPTURE(i, mask);
        Bytes bad = good;
        bad[i] ^= std::byte(mask);
        CHECK_THROWS_AS(armxfer::decode_container(bad, "ppo-checkpoint", "obs=4 act=2"), FormatError);
      }
    }
  }
  SECTION("trailing bytes") {
    Bytes bad = good;
    bad.push_back(std::byte{0});
    write_raw(path, bad);
    CHECK_THAT(format_error_of(load), Contains("trailing bytes: file has 1 bytes after the checksum"));
  }
  SECTION("a huge string length in the header") {
    Bytes bad = good;
    bad[8 + 4 + 7] = std::byte{0x40};
    write_raw(path, bad);
    CHECK_THAT(format_error_of(load), Contains("corrupt header: the kind in the header"));
  }
  SECTION("a missing file is an IoError") {
    CHECK_THROWS_AS(armxfer::load_container(dir / "absent.bin", "ppo-checkpoint", ""), armxfer::IoError);
  }
}
