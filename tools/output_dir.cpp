#include "output_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "clunk/errors.hpp"

namespace clunk::cli {
namespace fs = std::filesystem;

OutputDir::OutputDir(std::string path, bool force) : path_(std::move(path)), force_(force) {
  std::error_code ec;
  fs::create_directories(path_, ec);
  if (ec || !fs::is_directory(path_)) throw InputError(path_, "--out", "cannot create the directory");
  staging_ = path_ + "/.clunk-staging-" + std::to_string(::getpid());
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec)) throw InputError(path_, "--out", "cannot write into the directory");
}

OutputDir::~OutputDir() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void OutputDir::add(const std::string& name, const std::string& content) {
  if (!force_ && fs::exists(path_ + "/" + name))
    throw InputError(path_ + "/" + name, "output", "exists already (use --force to replace it)");
  std::ofstream out(staging_ + "/" + name, std::ios::binary);
  out << content;
  if (!out) throw InputError(path_ + "/" + name, "output", "write failed");
  files_.push_back(name);
}

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

void OutputDir::gnuplot(const std::string& script, const std::vector<std::string>& outputs) {
  for (const std::string& o : outputs)
    if (!force_ && fs::exists(path_ + "/" + o))
      throw InputError(path_ + "/" + o, "output", "exists already (use --force to replace it)");
  const std::string cmd = "cd '" + staging_ + "' && gnuplot '" + script + "' > gnuplot.log 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::ifstream log(staging_ + "/gnuplot.log");
    std::string line, last;
    while (std::getline(log, line))
      if (!line.empty()) last = line;
    throw InputError(path_ + "/" + script, "gnuplot", "rendering failed: " + last);
  }
  for (const std::string& o : outputs) {
    if (!fs::exists(staging_ + "/" + o)) throw InputError(path_ + "/" + o, "gnuplot", "did not write the file");
    files_.push_back(o);
  }
}

void OutputDir::commit() {
  for (const std::string& f : files_) {
    std::error_code ec;
    fs::rename(staging_ + "/" + f, path_ + "/" + f, ec);
    if (ec) throw InputError(path_ + "/" + f, "output", "cannot be written: " + ec.message());
  }
  files_.clear();
}

}  // namespace clunk::cli
