//! The `pdimpact` binary: everything lives in the library; see `pdimpact --help`.

fn main() -> std::process::ExitCode {
    pdimpact::cli::main()
}
