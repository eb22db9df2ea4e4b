// clunk: exact simulation of torsional systems with clearances, and the impulsive-source metrics.
// Exit codes: 0 success, 2 bad input (scene, option, file), 3 numerical or output (I/O) trouble (nothing
// written), 4 data written but some figures failed (doc/outputs.md), 1 anything else.
#include <malloc.h>
#include <stdlib.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "clunk/errors.hpp"
#include "clunk/version.hpp"
#include "commands.hpp"
#include "output_dir.hpp"
#include "provenance.hpp"
#include "safe_file.hpp"

int main(int argc, char** argv) {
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
  std::vector<clunk::cli::Command> commands{clunk::cli::register_modes(app), clunk::cli::register_simulate(app),
                                           clunk::cli::register_map(app), clunk::cli::register_converge(app),
                                           clunk::cli::register_stability(app),
                                           clunk::cli::register_controlled(app), clunk::cli::register_phase(app),
                                           clunk::cli::register_signal(app), clunk::cli::register_paper(app), clunk::cli::register_sweep(app),
                                           clunk::cli::register_study(app),
                                           clunk::cli::register_report(app)};
  clunk::cli::set_command_line(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "clunk: command line: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    for (auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const clunk::InputError& e) {
    std::cerr << "clunk: " << e.what() << '\n';
    return 2;
  } catch (const clunk::NumericalError& e) {
    std::cerr << "clunk: " << e.what() << '\n';
    return 3;
  } catch (const clunk::cli::FigureError& e) {  // the data were written, some figures were not
    std::cerr << "clunk: " << e.what() << '\n';
    return 4;
  } catch (const clunk::cli::OutputError& e) {  // writing a result failed
    std::cerr << "clunk: " << e.what() << '\n';
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "clunk: " << e.what() << '\n';
    return 1;
  }
  return 1;
}
