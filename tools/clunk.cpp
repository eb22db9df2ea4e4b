// clunk: exact simulation of torsional systems with clearances, and the impulsive-source metrics.
// Exit codes: 0 success, 2 bad input (scene, option, file), 3 numerical or output (I/O) trouble (nothing
// written), 4 data written but some figures failed (doc/outputs.md), 1 anything else.
#include <malloc.h>
#include <stdlib.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "clunk/errors.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/version.hpp"
#include "commands/commands.hpp"
#include "io/output_dir.hpp"
#include "output/provenance.hpp"
#include "io/safe_file.hpp"

namespace {

// A message for the terminal: a control character (C0, DEL, or C1 in UTF-8: ESC, BEL, NUL, U+009B ...) that
// came from a scene or a path is shown as \xNN for each of its bytes, never sent raw.
std::string printable(std::string_view text) {
  std::string s;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto u = static_cast<unsigned char>(text[i]);
    const bool c1 = u == 0xC2 && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
                    static_cast<unsigned char>(text[i + 1]) <= 0x9F;
    if (u >= 0x20 && u != 0x7f && !c1) {
      s += text[i];
      continue;
    }
    char hex[16];
    if (c1) std::snprintf(hex, sizeof hex, "\\xc2\\x%02x", static_cast<unsigned char>(text[++i]));
    else std::snprintf(hex, sizeof hex, "\\x%02x", u);
    s += hex;
  }
  return s;
}

int report(const std::exception& e, int code) {
  std::cerr << "clunk: " << printable(e.what()) << '\n';
  return code;
}

// Standard output flushed and checked: a write that failed (a full disk, /dev/full, a file-size limit)
// turns success into exit code 3 with one line, so that a cut output never ends with 0.
int checked_stdout(int code) {
  std::cout.flush();
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  const int why = errno;
  if (flushed && !std::ferror(stdout) && std::cout.good()) return code;
  if (code != 0 && code != 4) return code;  // an error is reported already
  const std::string reason = !flushed && why ? std::string("write failed: ") + std::strerror(why) : std::string("write failed");
  return report(clunk::cli::OutputError("standard output", reason), 3);
}

int run(std::vector<clunk::cli::Command>& commands) {
  try {
    for (auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const clunk::InputError& e) {
    return report(e, 2);
  } catch (const clunk::NumericalError& e) {
    return report(e, 3);
  } catch (const clunk::cli::FigureError& e) {  // the data were written, some figures were not
    return report(e, 4);
  } catch (const clunk::cli::OutputError& e) {  // writing a result failed
    return report(e, 3);
  } catch (const std::exception& e) {
    return report(e, 1);
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  clunk::cli::ignore_file_size_signal();  // a file-size limit: a failed write (exit 3), not a kill
  clunk::hdf5_no_exit_handler();          // a failed HDF5 close: exit 3, not a crash at exit (hdf5_table.hpp)
  // A large model's decompositions allocate and free matrices of 0.1 to 1 MB each (40 (2n)^2 bytes for n
  // inertias). glibc's defaults give each its own mmap, or trim the heap's top after each decomposition,
  // and the pages are faulted in again every time: on this project's virtual machine a third of a
  // 100-inertia decomposition's time. Blocks up to 32 MB come from the heap, and up to 16 MB of free space
  // at its top (a decomposition's temporaries: about 7 MB at n = 100) is kept for the next one.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 16 << 20);
  // OpenBLAS (the eigensolver of large models, loaded on first use: clunk/model/lapack.hpp) runs on one
  // thread; without this its library constructor would also start a worker that spins for a while, unused.
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  CLI::App app{"clunk: exact event-driven simulation of torsional systems with clearances"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "clunk " + std::string(clunk::version()) + " (git " + std::string(clunk::git_commit()) + ")");
  // Only the subcommand named first on the command line is registered when there is one: registering
  // every option of every subcommand was 2.2 M instructions of each run's start-up. With no
  // name first (--help, --version, a typo) all are, for the whole help and CLI11's own messages.
  // tests/cli_test.sh checks each name against the subcommand its function registers.
  using Register = clunk::cli::Command (*)(CLI::App&);
  static constexpr std::pair<std::string_view, Register> kSubcommands[] = {
      {"modes", clunk::cli::register_modes},         {"simulate", clunk::cli::register_simulate},
      {"map", clunk::cli::register_map},             {"converge", clunk::cli::register_converge},
      {"stability", clunk::cli::register_stability}, {"controlled", clunk::cli::register_controlled},
      {"phase", clunk::cli::register_phase},         {"signal", clunk::cli::register_signal},
      {"paper", clunk::cli::register_paper},         {"sweep", clunk::cli::register_sweep},
      {"study", clunk::cli::register_study},         {"report", clunk::cli::register_report}};
  std::vector<clunk::cli::Command> commands;
  const std::string_view first = argc > 1 ? std::string_view(argv[1]) : std::string_view();
  for (const auto& [name, add] : kSubcommands)
    if (name == first) commands.push_back(add(app));
  if (commands.empty())
    for (const auto& [name, add] : kSubcommands) commands.push_back(add(app));
  clunk::cli::set_command_line(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return checked_stdout(app.exit(e));  // --help, --version
    std::cerr << "clunk: command line: " << printable(e.what()) << " (see --help)\n";
    return 2;
  }
  return checked_stdout(run(commands));
}
