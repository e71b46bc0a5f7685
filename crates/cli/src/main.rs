//! `diagseq`: sequencing robotic diagnostic tasks with policy trees.
//!
//! Data goes to stdout, logs and errors to stderr; every error is one line
//! naming the file, field and value. Exit codes: 0 success, 1 bad input or a
//! failed run, 2 a usage error (clap), 141 when stdout is closed early
//! (`| head`): the process then ends quietly, as ripgrep and cargo do.

mod args;
mod bench;
mod commands;
mod export;
mod interrupt;
mod model_args;
mod output;
mod progress;
mod run;
mod trace;

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "diagseq", version, about = "Sequencing robotic diagnostic tasks: optimal policy trees by heuristics, exact search and MILP", long_about = None)]
struct Cli {
    #[command(subcommand)]
    cmd: commands::Cmd,
}

/// Gives SIGPIPE its default action, so that writing to a closed pipe ends
/// the process silently instead of panicking in `println!`.
fn default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_DFL at start-up, before
    // any thread exists, has no memory-safety preconditions.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Stack of the thread that runs a command (see `main`).
const COMMAND_STACK_BYTES: usize = 1 << 30;

fn main() -> ExitCode {
    default_sigpipe();
    let cli = Cli::parse();
    // The commands run on a thread with a large stack: a tree file may nest
    // one object per task on a path (up to MAX_TASKS levels), and reading,
    // checking and walking it recurse once per level. The main thread's
    // 8 MiB overflow at about 12,000 levels; untouched stack pages cost no
    // memory.
    let worker = std::thread::Builder::new()
        .name("diagseq".into())
        .stack_size(COMMAND_STACK_BYTES)
        .spawn(move || commands::dispatch(cli.cmd));
    let result = match worker {
        Ok(handle) => handle
            .join()
            .unwrap_or_else(|_| Err(anyhow::anyhow!("internal error: the command panicked"))),
        Err(e) => Err(anyhow::anyhow!("cannot start the command's thread: {e}")),
    };
    let code: u8 = match result {
        Ok(()) => 0,
        Err(e) => {
            output::note(&format!("error: {}", one_line(&chain_text(&e))));
            if e.downcast_ref::<args::Usage>().is_some() {
                2
            } else {
                1
            }
        }
    };
    if diagseq_runner::methods::solver_run_left_behind() {
        interrupt::exit(code.into());
    }
    ExitCode::from(code)
}

/// The error and its causes joined by ": ", a cause left out where the
/// message before it already says it (an error that shows its source in
/// its own message, as `#[error("invalid tree: {0}")]` over `#[from]`,
/// would otherwise print it twice).
fn chain_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if text.is_empty() {
            text = c;
        } else if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// Folds a multi-line message (a TOML caret diagram, say) into one line
/// that keeps its parts readable.
fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim_end)
        .filter(|l| !l.trim().is_empty())
        .collect::<Vec<_>>()
        .join(" | ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn a_cause_the_message_already_shows_is_not_repeated() {
        use std::fmt;
        #[derive(Debug)]
        struct Inner;
        impl fmt::Display for Inner {
            fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "bad cell")
            }
        }
        impl std::error::Error for Inner {}
        // As thiserror's #[error("invalid tree: {0}")] over #[from] Inner.
        #[derive(Debug)]
        struct Outer(Inner);
        impl fmt::Display for Outer {
            fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "invalid tree: {}", self.0)
            }
        }
        impl std::error::Error for Outer {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.0)
            }
        }
        let e = anyhow::Error::new(Outer(Inner)).context("t.json");
        assert_eq!(chain_text(&e), "t.json: invalid tree: bad cell");
        let e = anyhow::Error::new(Inner).context("t.json");
        assert_eq!(chain_text(&e), "t.json: bad cell");
    }

    #[test]
    fn every_argument_of_every_command_has_a_description() {
        let cmd = Cli::command();
        cmd.clone().debug_assert();
        for sub in cmd.get_subcommands() {
            assert!(sub.get_about().is_some(), "{} has no about", sub.get_name());
            for arg in sub.get_arguments() {
                let id = arg.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                assert!(
                    arg.get_help().is_some(),
                    "diagseq {} {id}: no description in --help",
                    sub.get_name()
                );
            }
        }
    }
}
