//! Serves the three.js replay page locally:
//! `cargo run --release -p rapier-demo --bin replay-server -- --trajectory PATH [--port 8080]`,
//! then open `http://127.0.0.1:8080/`. Installs three.js from the npm registry first if missing.

use clap::Parser;
use rapier_demo::replay::ReplayServer;
use std::path::PathBuf;

/// Serve the replay page and a trajectory file.
#[derive(Parser)]
struct Args {
    /// Trajectory written by `rapier-demo --scenario …` (served as /trajectory.json).
    #[arg(long)]
    trajectory: Option<PathBuf>,
    /// Port on 127.0.0.1.
    #[arg(long, default_value_t = 8080)]
    port: u16,
}

fn main() -> std::process::ExitCode {
    // Errors are one line, as rapier-demo's (clap's usage block left out).
    let args = match Args::try_parse() {
        Ok(args) => args,
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let line = suspension::domain::cli_error_line(&e.to_string());
            eprintln!("replay-server: {line}");
            return std::process::ExitCode::FAILURE;
        }
    };
    match run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("replay-server: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    // The trajectory is checked before installing or serving anything: a missing path or a
    // device (/dev/zero, which would be streamed forever) is refused now.
    if let Some(t) = &args.trajectory {
        if !t.is_file() {
            return Err(format!("--trajectory {}: not a regular file", t.display()).into());
        }
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("replay");
    let status = std::process::Command::new("bash")
        .arg(root.join("setup.sh"))
        .arg("--no-browser")
        .status()?;
    if !status.success() {
        return Err("replay/setup.sh failed (npm install three)".into());
    }
    let server = ReplayServer {
        root,
        trajectory: args.trajectory,
    };
    let listener = std::net::TcpListener::bind(("127.0.0.1", args.port))?;
    println!("replay at http://{}/", listener.local_addr()?);
    server.serve_on(listener);
    Ok(())
}
