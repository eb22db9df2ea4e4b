#include "io/safe_file.hpp"

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <fcntl.h>
#include <mutex>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>

#include "clunk/errors.hpp"

namespace clunk::cli {
namespace {

constexpr int kCreateFlags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;

// Every signal whose default action ends the process and that the environment sends (a terminal closed, a
// pipe's reader gone, a CPU limit, kill): each removes what is half written, then acts as it would have.
// SIGXFSZ is not among them: it is ignored (ignore_file_size_signal), so a file-size limit is a failed
// write (EFBIG), reported like a full disk.
constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGXCPU, SIGALRM, SIGUSR1, SIGUSR2};

std::string errno_text() { return std::strerror(errno); }

// The signal-cleanup registry. This is the one justified exception to the project's rule of no global
// mutable state: a signal handler receives nothing but the signal number and may make only
// async-signal-safe calls, so the paths it removes must sit in fixed static storage, registered when each
// file or directory is created. Each slot is published by a lock-free atomic state (written after the path,
// read before it), which a handler may read.
constexpr int kSlots = 1024;
enum SlotState : int { kFree = 0, kClaimed = 1, kFile = 2, kDirectory = 3 };
struct Slot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX]{};
};
static_assert(std::atomic<int>::is_always_lock_free);
// constinit: all zeros, so it lives in .bss and costs nothing until a slot is used. A dynamic initialiser
// (what GCC emitted without it) wrote every slot's state at start-up, 1024 pages faulted in by every run.
constinit Slot g_slots[kSlots];

extern "C" void clean_up_and_reraise(int sig) {
  for (Slot& s : g_slots)
    if (s.state.load(std::memory_order_acquire) == kFile) ::unlink(s.path);
  for (Slot& s : g_slots)
    if (s.state.load(std::memory_order_acquire) == kDirectory) ::rmdir(s.path);
  ::raise(sig);  // SA_RESETHAND restored the default action and SA_NODEFER lets it act at once
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int sig : kCleanupSignals) {
      struct sigaction old {};
      // Ignored (nohup) or handled by someone else: keep it.
      if (::sigaction(sig, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = clean_up_and_reraise;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESETHAND | SA_NODEFER;
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

void write_all(int fd, std::string_view data, const std::string& shown) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw OutputError(shown, "write failed: " + (n < 0 ? errno_text() : std::string("no progress")));
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}

// What a non-regular file is, for a message; nullptr for a regular file.
const char* special_kind(mode_t mode) {
  if (S_ISREG(mode)) return nullptr;
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

}  // namespace

void check_output_target(const std::string& path, bool force) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw InputError(path, "output", "cannot be examined: " + errno_text());
  }
  const char* kind = special_kind(st.st_mode);
  if (kind) throw InputError(path, "output", std::string("is ") + kind + ", which clunk never replaces (not even with --force)");
  if (!force) throw InputError(path, "output", "exists already (use --force to replace it)");
}

void write_new_file(const std::string& path, std::string_view content, const std::string& shown) {
  const int fd = ::open(path.c_str(), kCreateFlags, 0666);
  if (fd < 0) throw OutputError(shown, "cannot be created: " + errno_text());
  try {
    write_all(fd, content, shown);
  } catch (...) {
    ::close(fd);
    ::unlink(path.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const std::string why = errno_text();
    ::unlink(path.c_str());
    throw OutputError(shown, "close failed: " + why);
  }
}

SignalCleanup::SignalCleanup(const std::string& path, bool directory) {
  if (path.size() >= PATH_MAX) throw OutputError(path, "path too long");
  install_handlers();
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!g_slots[i].state.compare_exchange_strong(expected, kClaimed)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(directory ? kDirectory : kFile, std::memory_order_release);
    slot_ = i;
    return;
  }
  throw OutputError(path, "too many files staged at once");
}

SignalCleanup::~SignalCleanup() {
  if (slot_ >= 0) g_slots[slot_].state.store(kFree, std::memory_order_release);
}

SignalCleanup& SignalCleanup::operator=(SignalCleanup&& o) noexcept {
  if (this != &o) {
    if (slot_ >= 0) g_slots[slot_].state.store(kFree, std::memory_order_release);
    slot_ = std::exchange(o.slot_, -1);
  }
  return *this;
}

void forget_signal_cleanup() noexcept {
  for (Slot& s : g_slots) s.state.store(kFree, std::memory_order_relaxed);
}

void ignore_file_size_signal() {
  struct sigaction sa {};
  sa.sa_handler = SIG_IGN;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGXFSZ, &sa, nullptr);
}

void restore_file_size_signal_in_child() noexcept {
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGXFSZ, &sa, nullptr);
}

SignalBlock::SignalBlock() {
  sigset_t block;
  sigemptyset(&block);
  for (const int sig : kCleanupSignals) sigaddset(&block, sig);
  ::pthread_sigmask(SIG_BLOCK, &block, &old_);
}

SignalBlock::~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }

AtomicFile::AtomicFile(std::string path, bool force) : path_(std::move(path)), force_(force), own_fd_(true) {
  check_output_target(path_, force_);
  create_temporary([this](const std::string& tmp) {
    fd_ = ::open(tmp.c_str(), kCreateFlags, 0666);
    if (fd_ < 0 && errno != EEXIST) throw InputError(path_, "output", "cannot be written: " + errno_text());
    return fd_ >= 0;
  });
  buffer_.reserve(kBufferBytes);
}

AtomicFile::AtomicFile(std::string path, bool force, const std::function<void(const std::string&)>& create)
    : path_(std::move(path)), force_(force), own_fd_(false) {
  check_output_target(path_, force_);
  create_temporary([&](const std::string& tmp) {
    struct stat st {};
    if (::lstat(tmp.c_str(), &st) == 0) return false;  // taken (even by a planted link)
    create(tmp);
    return true;
  });
}

void AtomicFile::create_temporary(const std::function<bool(const std::string&)>& create) {
  const std::string base = path_ + ".tmp." + std::to_string(::getpid());
  for (int n = 0; n < 100; ++n) {  // a name taken already (even by a planted link) is skipped
    const std::string tmp = n == 0 ? base : base + "." + std::to_string(n);
    SignalBlock block;  // the temporary exists only while registered for cleanup
    if (!create(tmp)) continue;
    try {
      cleanup_ = SignalCleanup(tmp, false);
    } catch (...) {
      if (fd_ >= 0) ::close(std::exchange(fd_, -1));
      ::unlink(tmp.c_str());
      throw;
    }
    tmp_ = tmp;
    return;
  }
  throw InputError(path_, "output", "cannot create a temporary file beside it");
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFile::flush() {
  write_all(fd_, buffer_, path_);
  buffer_.clear();
}

void AtomicFile::write(std::string_view data) {
  if (!own_fd_ || tmp_.empty()) throw OutputError(path_, "write() on a file this AtomicFile does not write");
  if (buffer_.size() + data.size() > kBufferBytes) flush();
  if (data.size() >= kBufferBytes) write_all(fd_, data, path_);
  else buffer_.append(data);
}

void AtomicFile::commit() {
  if (own_fd_) {
    flush();
    if (::close(std::exchange(fd_, -1)) != 0) throw OutputError(path_, "close failed: " + errno_text());
  }
  check_output_target(path_, force_);  // again: the target may have changed while we wrote
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) throw OutputError(path_, "cannot be renamed into place: " + errno_text());
  tmp_.clear();
  cleanup_ = SignalCleanup();
}

}  // namespace clunk::cli
