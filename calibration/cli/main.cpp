// calidem: calibration of DEM parameters against laboratory tests. Parses the command line with
// the subcommands' CLI11 definitions and is the one place where errors are caught, printed and
// turned into an exit code: 2 for bad input (command line or files), 1 for other errors; the
// commands return their own codes (calibrate: 3 when stopped early).
#include "calibration/cli/commands.hpp"
#include "calibration/cli/help.hpp"
#include "calibration/cli/options.hpp"
#include "dem/input_error.hpp"
#include "dem/io/hdf5_file.hpp"

#include <cstdio>
#include <exception>
#include <string>
#include <string_view>

namespace {

using calidem::cli::Command;

void register_commands(CLI::App& app, std::vector<Command>& commands) {
  using namespace calidem::cli;
  for (auto* add : {add_demo, add_ept, add_k0, add_report, add_plot, add_calibrate, add_status, add_map,
                    add_predict, add_sensitivity, add_contact_curve, add_import_wpd, add_bench, add_archive})
    commands.push_back(add(app));
  commands.push_back(add_help(app, commands));
}

/// "expected 2 arguments, PARAMS.json OVERLAPS.csv, got 1": the message for a wrong count of
/// positionals, missing or extra.
std::string argument_count(const CLI::App& command, std::size_t extra) {
  std::size_t expected = 0, given = extra;
  std::string names;
  for (const CLI::Option* o : command.get_options()) {
    if (!o->get_positional()) continue;
    ++expected;
    given += o->count();
    names += " " + o->get_name();
  }
  if (expected == 0) return "takes no arguments, got " + std::to_string(given);
  return "expected " + std::to_string(expected) + (expected == 1 ? " argument," : " arguments,") + names +
         ", got " + std::to_string(given);
}

bool looks_like_option(const std::string& arg) {
  return arg.size() > 1 && arg[0] == '-' && !(arg[1] >= '0' && arg[1] <= '9') && arg[1] != '.';
}

std::string allowed_options(const CLI::App& command) {
  std::string list;
  for (const CLI::Option* o : command.get_options())
    if (!o->get_positional()) list += (list.empty() ? "" : ", ") + o->get_name();
  return list;
}

/// CLI11's errors in the form of the rest of the program's input errors ("--time: ..."), naming
/// the option and what it accepts. Validation errors already have that form (options.hpp).
std::string parse_message(const CLI::App& command, const CLI::ParseError& e) {
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    for (const CLI::Option* o : command.get_options())
      if (o->get_required() && o->count() == 0)
        return o->get_positional() ? argument_count(command, 0)
                                   : o->get_name() + ": required (" + o->get_description() + ")";
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    // "--time: 1 required S:number in (0, 1000] s missing": the value is missing (repeated options
    // take the last value, so that is the only mismatch left).
    const std::string what = e.what();
    const CLI::Option* o = command.get_option_no_throw(what.substr(0, what.find(':')));
    if (o) {
      const std::string type = o->get_type_name();
      const auto colon = type.find(':');
      return o->get_name() + ": needs a value (" + type.substr(0, colon) +
             (colon == std::string::npos ? "" : ": " + type.substr(colon + 1)) + ")";
    }
  }
  return e.what();
}

/// Unknown options and extra positionals, left over after the parse (the subcommands allow
/// extras so that this message, not CLI11's, says what is wrong).
void check_leftovers(const CLI::App& command) {
  const auto left = command.remaining();
  for (const auto& arg : left)
    if (looks_like_option(arg))
      throw dem::InputError(arg.substr(0, arg.find('=')),
                            "unknown option (allowed: " + allowed_options(command) + ")");
  if (!left.empty()) throw dem::InputError("", argument_count(command, left.size()));
}

} // namespace

int main(int argc, char** argv) {
  // Long runs write their progress to a log file: line buffering shows each line as it happens
  // (a pipe or file would otherwise hold up to a block, lost if the run is killed).
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  dem::io::hdf5_no_cleanup_at_exit(); // no crash at exit after a failed close (full disk)
  CLI::App app{"calidem: calibration of DEM parameters against laboratory tests", "calidem"};
  app.require_subcommand(1); // so that a command's extra argument is never read as another command
  app.set_help_flag();       // calidem --help: handled below, with the command list
  // A repeated option takes its last value, as the hand-written parser did.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  std::vector<Command> commands;
  register_commands(app, commands);
  for (auto& c : commands) {
    c.app->set_help_flag("-h,--help", "this help");
    c.app->allow_extras();
  }

  if (argc < 2) {
    std::fputs(calidem::cli::usage(commands).c_str(), stderr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "-h" || name == "--help") {
    std::fputs(calidem::cli::usage(commands).c_str(), stdout);
    return 0;
  }
  const Command* command = nullptr;
  for (const auto& c : commands)
    if (c.app->get_name() == name) command = &c;
  if (!command) {
    std::fprintf(stderr, "calidem: unknown command '%s'\n%s", argv[1], calidem::cli::usage(commands).c_str());
    return 2;
  }
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::fputs(calidem::cli::command_help(*command->app).c_str(), stdout);
      return 0;
    } catch (const CLI::ParseError& e) {
      throw dem::InputError("", parse_message(*command->app, e));
    }
    check_leftovers(*command->app);
    return command->run(calidem::cli::Args(argv + 2, argv + argc));
  } catch (const dem::InputError& e) {
    std::fprintf(stderr, "calidem %s: input error: %s\n", argv[1], e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "calidem %s: error: %s\n", argv[1], e.what());
    return 1;
  }
}
