// Output files written safely: every target is checked before anything is replaced, temporaries are
// created exclusively (never through a planted link), every write and close is checked, and whatever is
// half written is removed on an error and on every signal that ends the process (SIGINT, SIGTERM, SIGHUP,
// SIGPIPE, ...). A file-size limit (ulimit -f) is a failed write: SIGXFSZ is ignored, the write fails with
// EFBIG and is reported as any other (exit code 3).
#pragma once

#include <signal.h>

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace clunk::cli {

/// Input/output trouble while writing a result (a failed write, close or rename): exit code 3.
class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& path, const std::string& reason) : std::runtime_error(path + ": output: " + reason) {}
};

/// Throws InputError unless `path` may be written: it does not exist, or it is a regular file and `force`
/// is set. A symbolic link, directory, FIFO, device or socket is never replaced, with or without `force`.
void check_output_target(const std::string& path, bool force);

/// Creates `path` exclusively (O_EXCL | O_NOFOLLOW) and writes `content`, checking every write and the
/// close. Throws OutputError naming `shown` (and removes the file) on failure.
void write_new_file(const std::string& path, std::string_view content, const std::string& shown);

/// Ignores SIGXFSZ, so that writing beyond the file-size limit fails (EFBIG) instead of ending the process
/// with what it had written left behind. Called first thing in main().
void ignore_file_size_signal();
/// In a forked child before exec: SIGXFSZ's default action again (async-signal-safe).
void restore_file_size_signal_in_child() noexcept;

/// Registers a path that is removed (unlink, or rmdir for a directory) if a signal ends the process
/// (SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGXCPU, SIGALRM, SIGUSR1, SIGUSR2) while
/// the registration lives. Register only paths this process created.
class SignalCleanup {
 public:
  SignalCleanup() = default;
  SignalCleanup(const std::string& path, bool directory);
  ~SignalCleanup();
  SignalCleanup(SignalCleanup&& o) noexcept : slot_(o.slot_) { o.slot_ = -1; }
  SignalCleanup& operator=(SignalCleanup&& o) noexcept;
  SignalCleanup(const SignalCleanup&) = delete;
  SignalCleanup& operator=(const SignalCleanup&) = delete;

 private:
  int slot_ = -1;
};

/// Drops every registration without removing anything: for a forked child before exec (async-signal-safe).
void forget_signal_cleanup() noexcept;

/// Blocks those signals in this thread while it lives, so that creating a file and registering it
/// for cleanup happen together.
class SignalBlock {
 public:
  SignalBlock();
  ~SignalBlock();
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;
  /// In a child forked inside the block: restores the mask the parent had (async-signal-safe).
  void restore_in_child() const noexcept { ::sigprocmask(SIG_SETMASK, &old_, nullptr); }

 private:
  sigset_t old_;
};

/// One output file written through a temporary beside it and renamed into place by commit(): the target
/// is checked first (check_output_target), the temporary is created exclusively, and a failure before or
/// during commit() leaves the target as it was and no temporary. write() goes through a buffer of
/// kBufferBytes, so a file of any size is streamed to disk in fixed memory as it is produced.
class AtomicFile {
 public:
  static constexpr std::size_t kBufferBytes = std::size_t{1} << 16;

  AtomicFile(std::string path, bool force);
  /// For a file that another writer (libhdf5) creates and fills: `create` makes the file at the temporary
  /// name it is given, exclusively (O_CREAT | O_EXCL, so never through a link), or throws. A name that is
  /// taken already is skipped before `create` sees it. write() is not available then; the writer must
  /// close the file before commit().
  AtomicFile(std::string path, bool force, const std::function<void(const std::string& temporary)>& create);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends `data` (buffered); throws OutputError on failure.
  void write(std::string_view data);
  /// Writes what is buffered, closes the temporary (checked) and renames it onto the target.
  void commit();
  const std::string& path() const { return path_; }
  /// The temporary's name (empty once committed).
  const std::string& temporary() const { return tmp_; }

 private:
  // Tries base, base.1, ...: `create` makes the named file and returns false if the name is taken.
  void create_temporary(const std::function<bool(const std::string&)>& create);
  void flush();
  std::string path_, tmp_;
  bool force_;
  bool own_fd_;  // written through fd_ (else by the writer that created the file)
  int fd_ = -1;
  std::string buffer_;
  SignalCleanup cleanup_;
};

}  // namespace clunk::cli
