// oedo: quasistatic compaction of colloidal aggregates. Input errors print one line and exit 2;
// any other failure exits 1; a run that finished with unsettled steps exits 3, one stopped by a
// signal 128 + its number; nothing half-written is left at an output path.
#include <cstdio>
#include <exception>
#include <functional>
#include <string>

#include "commands.hpp"
#include "oedo/scene/errors.hpp"
#include "oedo/solve/blas_library.hpp"
#include "oedo/solve/heap_tuning.hpp"
#include "oedo/version.hpp"

int main(int argc, char** argv) {
  oedo::keep_freed_heap_memory();
  CLI::App app{"oedo: quasistatic compaction of colloidal aggregates under uniaxial pressure"};
  app.set_version_flag("--version", std::function<std::string()>([] {
                         return std::string("oedo ") + oedo::kVersion + "\nblas: " + oedo::blas_description();
                       }));
  app.require_subcommand(1);
  oedo::cli::add_scene_command(app);
  oedo::cli::add_build_command(app);
  oedo::cli::add_info_command(app);
  oedo::cli::add_run_command(app);
  oedo::cli::add_export_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const oedo::cli::Interrupted& e) {
    std::fprintf(stderr, "oedo: %s\n", e.what());
    return 128 + e.signal;
  } catch (const oedo::cli::UnsettledSteps& e) {
    std::fprintf(stderr, "oedo: warning: %s\n", e.what());
    return 3;
  } catch (const oedo::InputError& e) {
    std::fprintf(stderr, "oedo: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "oedo: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
