// hemline — command-line entry. Every failure: non-zero exit and one line on stderr.
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hemline: perceive and handle clothes through their openings"};
  app.set_version_flag("--version", std::string("hemline ") + HEMLINE_VERSION);
  app.require_subcommand(1);
  hemline::cli::add_info(app);
  hemline::cli::add_convert(app);
  hemline::cli::add_demo(app);
  hemline::cli::add_filter(app);
  hemline::cli::add_model(app);
  hemline::cli::add_policy(app);
  hemline::cli::add_sim(app);
  hemline::cli::add_detect(app);
  hemline::cli::add_task(app);
  hemline::cli::add_merge(app);
  hemline::cli::add_head(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "hemline: " << e.what() << " (see hemline --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hemline: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
