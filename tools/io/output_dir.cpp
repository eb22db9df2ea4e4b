#include "io/output_dir.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "clunk/errors.hpp"
#include "io/figure_check.hpp"

namespace clunk::cli {
namespace fs = std::filesystem;

namespace {

bool is_regular(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// Runs `program args...` in `dir` with stdin from /dev/null and stdout and stderr to `log`, without a
// shell; returns the wait status.
int run_in(const std::string& dir, const std::string& program, const std::vector<std::string>& args, const std::string& log) {
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (in < 0 || out < 0) {
    const std::string why = std::strerror(errno);
    if (in >= 0) ::close(in);
    if (out >= 0) ::close(out);
    throw OutputError(log, "cannot be created: " + why);
  }
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  int fork_errno = 0;
  {
    SignalBlock block;  // the child must not run the parent's cleanup before it has forgotten it
    pid = ::fork();
    fork_errno = errno;
    if (pid == 0) {  // the child: async-signal-safe calls only
      forget_signal_cleanup();
      restore_file_size_signal_in_child();
      block.restore_in_child();
      if (::chdir(dir.c_str()) != 0 || ::dup2(in, 0) < 0 || ::dup2(out, 1) < 0 || ::dup2(out, 2) < 0) ::_exit(126);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ::close(in);
  ::close(out);
  if (pid < 0) throw OutputError(program, std::string("cannot be started: ") + std::strerror(fork_errno));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw OutputError(program, std::string("cannot be waited for: ") + std::strerror(errno));
  return status;
}

bool read_whole(const std::string& path, std::string* bytes) {
  std::ifstream in(path, std::ios::binary);
  bytes->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

std::string last_line(const std::string& path) {
  std::ifstream log(path);
  std::string line, last;
  while (std::getline(log, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace

std::optional<std::string> find_program(const std::string& program) {
  const char* env = std::getenv("PATH");
  const std::string path = env ? env : "/usr/bin:/bin";
  for (std::size_t begin = 0;;) {
    const std::size_t end = path.find(':', begin);
    const std::string dir = path.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + program;  // empty: the current directory
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0) {
      std::error_code ec;
      const fs::path absolute = fs::absolute(candidate, ec);
      if (!ec) return absolute.string();
    }
    if (end == std::string::npos) return std::nullopt;
    begin = end + 1;
  }
}

bool have_gnuplot() { return find_program("gnuplot").has_value(); }

std::string gnuplot_string(std::string_view text) {
  std::string s = "'";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'') s += "''";
    else if (u < 0x20 || u == 0x7f || c == '`') s += '?';
    else s += c;
  }
  return s + "'";
}

OutputDir::OutputDir(std::string path, bool force) : path_(std::move(path)), force_(force) {
  std::error_code ec;
  if (path_.empty()) throw InputError("--out", "\"\"", "is empty: name the output directory");
  fs::create_directories(path_, ec);
  if (ec) throw InputError(path_, "--out", "cannot create the directory: " + ec.message());
  if (!fs::is_directory(path_)) throw InputError(path_, "--out", "is not a directory");
  std::string pattern = path_ + "/.clunk-staging-" + std::to_string(::getpid()) + "-XXXXXX";
  SignalBlock block;  // the staging directory exists only while registered for cleanup
  if (!::mkdtemp(pattern.data())) throw InputError(path_, "--out", std::string("cannot write into the directory: ") + std::strerror(errno));
  staging_ = pattern;
  staging_cleanup_ = SignalCleanup(staging_, true);
}

OutputDir::~OutputDir() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void OutputDir::stage(const std::string& name) {
  check_output_target(path_ + "/" + name, force_);
  file_cleanups_.emplace_back(staging_ + "/" + name, false);
}

void OutputDir::add(const std::string& name, const std::string& content) {
  stage(name);
  const auto ends_with = [&](std::string_view tail) { return name.size() >= tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0; };
  const bool table = ends_with(".csv") || ends_with(".dat");
  write_new_file(staging_ + "/" + name, table ? provenance_ + content : content, path_ + "/" + name);
  files_.push_back(name);
}

void OutputDir::gnuplot(const std::string& script, const std::vector<std::string>& outputs) {
  // Known before any work is spent: bad input (exit 2, nothing written), not a failed figure.
  if (!have_gnuplot()) throw InputError("--out", "gnuplot", "gnuplot is not installed (not found on PATH; install gnuplot-nox)");
  for (const std::string& o : outputs) stage(o);
  figures_.push_back({script, outputs});
}

std::string OutputDir::render(const Figure& f) {
  const std::optional<std::string> program = find_program("gnuplot");
  if (!program) return "gnuplot is not installed (not found on PATH; install gnuplot-nox)";
  const std::string log = f.script + ".log";
  file_cleanups_.emplace_back(staging_ + "/" + log, false);
  const int status = run_in(staging_, *program, {"./" + f.script}, staging_ + "/" + log);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string why = last_line(staging_ + "/" + log);
    return "rendering " + f.script + " failed: " + (why.empty() ? "no message" : why);
  }
  for (const std::string& o : f.outputs) {
    if (!is_regular(staging_ + "/" + o)) return "rendering " + f.script + " did not write the file";
    // gnuplot exits 0 after a failed write (a full disk, a file-size limit): the file is read back whole.
    std::string bytes;
    if (!read_whole(staging_ + "/" + o, &bytes)) return "rendering " + f.script + " wrote a file that cannot be read back";
    const std::string bad = figure_problem(o, bytes);
    if (!bad.empty()) return "rendering " + f.script + " wrote a bad file (" + bad + ")";
  }
  return "";
}

void OutputDir::commit() {
  std::vector<std::string> failed, failed_targets;
  for (const Figure& f : figures_) {
    const std::string why = render(f);
    for (const std::string& o : f.outputs) {
      if (why.empty()) files_.push_back(o);
      else failed.push_back(path_ + "/" + o + ": gnuplot: " + why), failed_targets.push_back(o);
    }
  }
  figures_.clear();
  for (const std::string& f : files_) check_output_target(path_ + "/" + f, force_);  // all before any is moved
  for (const std::string& f : failed_targets) check_output_target(path_ + "/" + f, force_);
  for (const std::string& f : files_)
    if (::rename((staging_ + "/" + f).c_str(), (path_ + "/" + f).c_str()) != 0)
      throw OutputError(path_ + "/" + f, std::string("cannot be moved into place: ") + std::strerror(errno));
  files_.clear();
  // A figure that failed leaves no file of an earlier run beside the new data (only a regular file, which
  // check_output_target allowed to be replaced).
  for (const std::string& f : failed_targets)
    if (::unlink((path_ + "/" + f).c_str()) != 0 && errno != ENOENT)
      throw OutputError(path_ + "/" + f, std::string("an earlier figure cannot be removed: ") + std::strerror(errno));
  if (!failed.empty()) {
    std::string what = std::to_string(failed.size()) + " figure(s) failed, the data were written: ";
    for (std::size_t i = 0; i < failed.size(); ++i) {
      if (i) what += "; ";
      what += failed[i];
    }
    throw FigureError(what);
  }
}

}  // namespace clunk::cli
