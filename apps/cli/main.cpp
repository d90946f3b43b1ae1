// sinsalign: the command-line simulator. A thin client: argument parsing, files, printing.
// Everything it computes comes from the core library; each subcommand is in its own file.
// Exit status: 0 success, 2 bad input (one-line message on standard error, no output file
// written), 1 internal error.
#include <CLI/CLI.hpp>
#include <iostream>
#include <stdexcept>
#include <string>

#include "common.hpp"
#include "io/cli_errors.hpp"
#include "io/errors.hpp"
#include "mpi/mpi_campaign.hpp"

int main(int argc, char** argv) {
    using namespace sinsalign;
    const mpi::Session mpi_session(argc, argv);  // MPI only when started by mpirun / srun
    CLI::App app{"sinsalign: initial alignment of a strapdown INS on an inclined launcher"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("sinsalign ") + SINSALIGN_VERSION);

    // Each subcommand stores its action here; only one is ever parsed.
    cli::Action action;
    cli::add_align_command(app, action);
    cli::add_simulate_command(app, action);
    cli::add_filters_command(app, action);
    cli::add_fly_command(app, action);
    cli::add_montecarlo_command(app, action);
    cli::add_compare_command(app, action);
    cli::add_init_command(app, action);
    cli::add_check_command(app, action);
    cli::add_sweep_command(app, action);
    cli::add_noise_command(app, action);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return io::exit_for_parse_error(app, e);
    }
    // under MPI an error of one rank ends them all (the others may wait in a collective)
    const auto fail = [](int status) {
        mpi::abort_all(status);
        return status;
    };
    const std::string where =
        mpi::size() > 1 ? " (rank " + std::to_string(mpi::rank()) + ")" : std::string();
    try {
        if (action) return action();
    } catch (const io::InputError& e) {
        std::cerr << "sinsalign: error" << where << ": " << e.what() << '\n';
        return fail(2);
    } catch (const std::invalid_argument& e) {
        std::cerr << io::error_line(e.what()) << where << '\n';
        return fail(2);
    } catch (const std::exception& e) {
        std::cerr << io::error_line(e.what(), "internal error") << where << '\n';
        return fail(1);
    }
    return 0;
}
