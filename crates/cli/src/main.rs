//! `regrasp`: collect tactile grasp data in simulation, train the grasp-quality network, plan
//! regrasps and evaluate them. The command line lives in the library ([`regrasp_cli::run`]), which
//! the Python package's `regrasp` command runs too.

fn main() {
    let code = regrasp_cli::run(std::env::args_os(), regrasp_cli::Host::Binary);
    std::process::exit(code);
}
