#pragma once
// The study's stage cache and task scheduler.
//
// A stage is a directory results/<name>/stages/<stage>-<key>/ whose key is a hash of the stage's
// configuration and of its inputs' keys. A stage is built in <dir>.partial and renamed into place
// with a stage.json marker written last, so a run killed at any point leaves either a finished
// stage or nothing; a second run reuses finished stages and redoes the rest. A stage is claimed
// while it is built (`StageClaim`), so two runs on one results folder, on one machine or on
// machines that share the filesystem, never build the same stage at once: the second waits for
// the first and reuses its result.
#include <armxfer/core/error.hpp>
#include <armxfer/core/reflect.hpp>
#include <armxfer/io/binary.hpp>
#include <armxfer/io/json.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>
#include <vector>

namespace armxfer::study {

/// FNV-1a 64 of `text`.
inline std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

inline std::string hex16(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

/// One cached stage: its name, key and directory.
struct Stage {
  std::string name;
  std::string key;  // 16 hex digits
  std::filesystem::path dir;
  [[nodiscard]] bool done() const { return std::filesystem::exists(dir / "stage.json"); }
  [[nodiscard]] std::filesystem::path operator/(const std::string& file) const { return dir / file; }
};

/// The stage `name` keyed by `description` (its full configuration and its inputs' keys).
inline Stage make_stage(const std::filesystem::path& root, const std::string& name, const std::string& description) {
  const std::string key = hex16(fnv1a64(name + "\n" + description));
  return {name, key, root / (name + "-" + key)};
}

/// `pid@host`: who holds a claim, as written into its lock file.
inline std::string claim_holder_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "unknown-host");
  return concat(::getpid(), "@", host);
}

/// An exclusive claim on a stage, held from construction to destruction: an open-file-description
/// lock (`fcntl(F_OFD_SETLKW)`) on `<stage dir>.lock`. Processes and threads exclude each other;
/// the kernel (or the NFS server) releases it when the holder dies, so a killed run never leaves a
/// stage claimed. The file names its holder (`claim_holder_name`). When the stage is claimed by
/// another, `on_wait(holder)` is called once and the constructor blocks until the claim is free.
class StageClaim {
 public:
  StageClaim(const std::filesystem::path& lock_file, const std::function<void(const std::string&)>& on_wait)
      : path_(lock_file) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError(concat("cannot open the stage claim \"", path_.string(), "\": ", std::strerror(errno)));
    struct flock fl {};
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    if (::fcntl(fd_, F_OFD_SETLK, &fl) != 0) {
      if (errno != EAGAIN && errno != EACCES) fail("cannot claim");
      if (on_wait) on_wait(holder());
      while (::fcntl(fd_, F_OFD_SETLKW, &fl) != 0)
        if (errno != EINTR) fail("cannot wait for");
    }
    const std::string me = claim_holder_name() + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != ssize_t(me.size())) fail("cannot write");
  }
  StageClaim(const StageClaim&) = delete;
  StageClaim& operator=(const StageClaim&) = delete;
  /// Releases the claim (closing the file releases the lock).
  ~StageClaim() { ::close(fd_); }

  /// Releases the claim and removes its file; for a finished stage only, whose marker makes any
  /// later claimant return at once.
  void release_finished() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }

 private:
  [[noreturn]] void fail(const char* what) const {
    const int e = errno;
    ::close(fd_);
    throw IoError(concat(what, " the stage claim \"", path_.string(), "\": ", std::strerror(e)));
  }
  std::string holder() const {
    char buf[300] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    std::string h(buf, n > 0 ? std::size_t(n) : 0);
    while (!h.empty() && (h.back() == '\n' || h.back() == '\r')) h.pop_back();
    return h.empty() ? std::string("another process") : "process " + h;
  }

  std::filesystem::path path_;
  int fd_ = -1;
};

/// The message of a run that finds `stage` claimed by `holder`.
inline void report_stage_wait(const Stage& stage, const std::string& holder) {
  std::fprintf(stderr, "[study] stage %s-%s is being built by %s; waiting to reuse it\n", stage.name.c_str(),
               stage.key.c_str(), holder.c_str());
}

/// Builds `stage` with `build(tmp_dir)` unless it is done; atomic: `build` writes into a fresh
/// partial directory, which is renamed into place after its stage.json marker is written. The
/// stage is claimed (`StageClaim`) for the whole build: a run that finds it claimed waits
/// (`on_wait` is told by whom) and then reuses the finished stage, or builds it if the holder
/// died first.
inline void build_stage(const Stage& stage, const std::string& description,
                        const std::function<void(const std::filesystem::path&)>& build,
                        const std::function<void(const std::string&)>& on_wait =
                            [](const std::string&) {}) {
  namespace fs = std::filesystem;
  if (stage.done()) return;
  StageClaim claim(stage.dir.string() + ".lock", [&](const std::string& holder) {
    report_stage_wait(stage, holder);
    on_wait(holder);
  });
  if (stage.done()) return;  // built by the run that held the claim
  const fs::path tmp = stage.dir.string() + ".partial-" + std::to_string(::getpid());
  // Partial directories of this stage are left by killed runs (a live builder holds the claim):
  // garbage, removed.
  const std::string stale = stage.dir.filename().string() + ".partial-";
  for (const auto& e : fs::directory_iterator(stage.dir.parent_path()))
    if (e.path().filename().string().rfind(stale, 0) == 0) fs::remove_all(e.path());
  fs::create_directories(tmp);
  build(tmp);
  JsonWriter marker(2);
  marker.begin_object().field("name", stage.name).field("key", stage.key).field("description", description).end_object();
  marker.save(tmp / "stage.json");
  fs::remove_all(stage.dir);  // a stale directory without marker (cannot normally happen)
  fs::rename(tmp, stage.dir);
  claim.release_finished();
}

/// A task of the study: runs `fn` once all of `deps` (indices of earlier tasks) are finished.
struct StageTask {
  std::string name;
  std::vector<std::size_t> deps;
  std::function<void()> fn;
  std::int64_t planned_steps = 0;  // environment steps it will run (0 if cached)
  std::string key;                 // the stage's key (16 hex digits)
  bool cached = false;             // finished by an earlier run: `fn` does nothing
};

/// Progress shared by the running tasks and the display.
struct Progress {
  std::atomic<std::int64_t> steps{0};  // environment steps done in this run
  std::int64_t planned = 0;            // environment steps this run will do
  std::atomic<int> finished{0};
  int total = 0;
  std::mutex mu;
  std::vector<std::string> running;  // names of the running tasks
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

/// Runs `tasks` on `workers` threads in dependency order (the first ready task in list order
/// first), with a progress line on stderr every `interval_s` seconds unless `quiet`. Results do
/// not depend on the order: each task is deterministic given its inputs. The first exception
/// stops the scheduling of new tasks and is rethrown once the running ones have finished.
inline void run_tasks(std::vector<StageTask>& tasks, int workers, Progress& prog, bool quiet) {
  const std::size_t n = tasks.size();
  std::vector<int> state(n, 0);  // 0 waiting, 1 running, 2 done
  std::mutex mu;
  std::condition_variable cv;
  std::exception_ptr error;
  std::size_t done = 0;
  prog.total = int(n);
  auto ready = [&](std::size_t i) {
    if (state[i] != 0) return false;
    for (std::size_t d : tasks[i].deps)
      if (state[d] != 2) return false;
    return true;
  };
  auto worker = [&] {
    std::unique_lock lock(mu);
    for (;;) {
      std::size_t pick = n;
      cv.wait(lock, [&] {
        if (error || done == n) return true;
        for (std::size_t i = 0; i < n; ++i)
          if (ready(i)) return pick = i, true;
        return false;
      });
      if (error || pick == n) return;
      state[pick] = 1;
      {
        std::lock_guard g(prog.mu);
        prog.running.push_back(tasks[pick].name);
      }
      lock.unlock();
      std::exception_ptr e;
      try {
        tasks[pick].fn();
      } catch (...) {
        e = std::current_exception();
      }
      lock.lock();
      {
        std::lock_guard g(prog.mu);
        std::erase(prog.running, tasks[pick].name);
      }
      state[pick] = 2;
      ++done;
      ++prog.finished;
      if (e && !error) error = e;
      cv.notify_all();
      if (done == n) return;
    }
  };
  std::atomic<bool> stop_display{false};
  std::thread display([&] {
    if (quiet) return;
    const bool tty = ::isatty(2);
    int tick = 0;
    while (!stop_display) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      if (++tick % (tty ? 8 : 60) != 0) continue;
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - prog.start).count();
      const double s = double(prog.steps.load());
      const double rate = s / std::max(t, 1e-9);
      std::string running;
      {
        std::lock_guard g(prog.mu);
        for (const auto& r : prog.running) running += (running.empty() ? "" : ", ") + r;
      }
      const double left = rate > 0 ? std::max(0.0, double(prog.planned) - s) / rate : 0.0;
      std::fprintf(stderr, "%s[study] stage %d/%d  %.1fM/%.1fM env steps  %.0fk steps/s  elapsed %.0f s  left ~%.0f s  running: %s%s",
                   tty ? "\r\033[K" : "", prog.finished.load(), prog.total, s / 1e6, double(prog.planned) / 1e6,
                   rate / 1e3, t, left, running.c_str(), tty ? "" : "\n");
    }
    if (tty) std::fprintf(stderr, "\n");
  });
  std::vector<std::thread> pool;
  for (int w = 0; w < std::max(1, workers); ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  stop_display = true;
  display.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace armxfer::study
