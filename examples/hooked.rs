//! `bogieopt` with its test hooks on (`io::enable_test_hooks`): the binary that the
//! hardening tests run to abort a run after a given write (`BOGIEOPT_TEST_ABORT_AFTER`) or
//! to fail one as a full disk would (`BOGIEOPT_TEST_FAIL_WRITE`). `cargo test` builds it;
//! the shipped `bogieopt` ignores those variables.

fn main() {
    bogieopt::io::enable_test_hooks();
    std::process::exit(bogieopt::cli::main());
}
