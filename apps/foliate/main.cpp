// foliate: nested leaves of a closed triangle mesh by inverted Hele-Shaw flow (docs/cli.md).
// Thin: parse, call the library, map each exception type to its documented exit code.
#include <csignal>
#include <iostream>

#include "cli.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/version.hpp"

namespace {

void on_signal(int sig) {
  foliate::cli::interrupter().request();
  std::signal(sig, SIG_DFL);  // a second Ctrl-C ends the process at once
}

}  // namespace

int main(int argc, char** argv) {
  using namespace foliate;
  using namespace foliate::cli;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  CLI::App app{"foliate: decompose the interior of a closed triangle mesh into nested leaves that shrink to a\n"
               "sphere around an injection point (Cohen and Ben-Chen 2019, inverted Hele-Shaw flow).\n"
               "Without an INPUT file the commands use an embedded default shape.\n"
               "Exit codes: 0 ok, 1 batch: some inputs failed, 64 usage, 65 invalid input data, 66 input missing or unreadable,\n"
               "70 internal or solver failure, 73 cannot create output, 74 I/O error, 130 interrupted."};
  app.set_version_flag("--version", std::string("foliate ") + version() + " (" + git_commit() + ")");
  app.require_subcommand(1);
  int exit_code = kOk;
  add_inspect(app, exit_code);
  add_run(app, exit_code);
  add_compare(app, exit_code);
  add_map(app, exit_code);
  add_render(app, exit_code);
  add_batch(app, exit_code);
  try {
    app.parse(argc, argv);
    return exit_code;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kUsage;
  } catch (const UsageError& e) {
    std::cerr << "foliate: " << e.what() << "\n";
    return kUsage;
  } catch (const InvalidInput& e) {
    std::cerr << "foliate: invalid input: " << e.what() << "\n";
    return kDataErr;
  } catch (const InputUnreadable& e) {
    std::cerr << "foliate: " << e.what() << "\n";
    return kNoInput;
  } catch (const OutputError& e) {
    std::cerr << "foliate: " << e.what() << "\n";
    return kCantCreate;
  } catch (const IoError& e) {
    std::cerr << "foliate: I/O error: " << e.what() << "\n";
    return kIoErr;
  } catch (const Interrupted& e) {
    std::cerr << "foliate: " << e.what() << "\n";
    return kInterrupted;
  } catch (const ResourceError& e) {
    std::cerr << "foliate: " << e.what() << "\n";  // names the bound or the failed allocation
    return kSoftware;
  } catch (const SolverError& e) {
    std::cerr << "foliate: solver failure: " << e.what() << "\n";
    return kSoftware;
  } catch (const std::bad_alloc&) {
    std::cerr << "foliate: out of memory\n";
    return kSoftware;
  } catch (const std::exception& e) {
    std::cerr << "foliate: internal error: " << e.what() << "\n";
    return kSoftware;
  }
}
