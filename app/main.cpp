// mimi: one executable, one subcommand per job. Bad input exits 2 with one line on stderr.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/printable_sink.h"
#include "engine/recorder.h"
#include "engine/utf8.h"

int main(int argc, char** argv) {
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "mimi", mimi::printable(std::make_shared<spdlog::sinks::stderr_color_sink_mt>())));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  // FFmpeg writes its own lines on stderr when OpenCV cannot read a video ("moov atom not
  // found"); mimi says what failed in its one line. Setting the variable oneself shows them.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  setenv("OPENCV_LOG_LEVEL", "FATAL", 0);  // OpenCV's own ("Failed to initialize VideoWriter")

  CLI::App app{"MIMI Studio: human-in-the-loop interface co-adaptation by mutual information"};
  app.set_version_flag("--version", MIMI_VERSION);
  app.require_subcommand(1, 1);
  std::vector<mimi::Subcommand> subcommands = {
      mimi::add_pilot_command(app),    mimi::add_render_command(app),
      mimi::add_bench_command(app),    mimi::add_score_command(app),
      mimi::add_propose_command(app),  mimi::add_sim_command(app),
      mimi::add_study_command(app),    mimi::add_replay_command(app),
      mimi::add_eval_command(app),     mimi::add_export_command(app),
      mimi::add_hands_command(app),    mimi::add_send_command(app),
      mimi::add_texts_command(app),    mimi::add_note_command(app),
      mimi::add_sessions_command(app),
  };
  mimi::check_option_values(app);

  // CLI11 reports a mistyped subcommand as a missing one; name it instead.
  auto is_subcommand = [&](const std::string& name) {
    for (const auto& sub : subcommands)
      if (sub.cli->get_name() == name) return true;
    return false;
  };
  if (argc > 1 && argv[1][0] != '-' && !is_subcommand(argv[1])) {
    std::cerr << "mimi: error: unknown subcommand '" << mimi::printable_line(argv[1])
              << "' (see mimi --help)\n";
    return 2;
  }
  // CLI11 takes "--data-dir=" (an empty value) as "--data-dir" and then the next argument as its
  // value: `--data-dir= --json` made a folder named --json. Refused as the empty value it is.
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;  // what follows is positional
    if (arg.starts_with("--") && arg.size() > 3 && arg.back() == '=' &&
        arg.find('=') == arg.size() - 1) {
      std::cerr << "mimi: error: " << mimi::printable_line(arg.substr(0, arg.size() - 1))
                << ": an empty value (see mimi --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "mimi: error: " << mimi::printable_line(e.what()) << " (see mimi --help)\n";
    return 2;
  }

  for (const auto& sub : subcommands) {
    if (!sub.cli->parsed()) continue;
    try {
      return sub.run();
    } catch (const mimi::UsageError& e) {
      std::cerr << "mimi " << sub.cli->get_name() << ": error: " << mimi::printable_line(e.what())
                << "\n";
      return 2;
    } catch (const std::invalid_argument& e) {
      std::cerr << "mimi " << sub.cli->get_name() << ": error: " << mimi::printable_line(e.what())
                << "\n";
      return 2;
    } catch (const mimi::RecordingWriteError& e) {  // a full disk, say: not a bug
      std::cerr << "mimi " << sub.cli->get_name() << ": error: " << mimi::printable_line(e.what())
                << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "mimi " << sub.cli->get_name()
                << ": internal error: " << mimi::printable_line(e.what()) << "\n";
      return 1;
    }
  }
  return 2;
}
