//! The TUI end to end, in a real terminal: tmux runs `potroll tui` in a detached 80×24
//! pane; keys are sent, the pane is read back. Skips (with a note) when tmux is absent.

mod common;
use common::*;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A tmux server of our own (unique socket), killed when dropped.
struct Tmux {
    socket: String,
}

impl Tmux {
    fn run(&self, args: &[&str]) -> Output {
        Command::new("tmux")
            .arg("-L")
            .arg(&self.socket)
            .args(args)
            .output()
            .expect("run tmux")
    }

    fn pane(&self) -> String {
        String::from_utf8_lossy(&self.run(&["capture-pane", "-p", "-t", "t"]).stdout).into_owned()
    }

    fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", "t"];
        args.extend_from_slice(keys);
        assert!(self.run(&args).status.success());
    }

    /// Waits (up to `secs`) until the pane satisfies `ok`; returns the last capture.
    fn wait(&self, secs: u64, what: &str, ok: impl Fn(&str) -> bool) -> String {
        let start = Instant::now();
        loop {
            let p = self.pane();
            if ok(&p) {
                return p;
            }
            assert!(
                start.elapsed() <= Duration::from_secs(secs),
                "timed out waiting for {what}; the pane shows:\n{p}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.run(&["kill-server"]);
    }
}

/// The ε shown in the header ("ε 0.123").
fn epsilon(pane: &str) -> Option<String> {
    let line = pane.lines().next()?;
    let at = line.find("ε ")?;
    Some(
        line[at + "ε ".len()..]
            .split_whitespace()
            .next()?
            .to_string(),
    )
}

/// Does the pane hold a line that ends with `text` (after a prompt, perhaps), not just the
/// typed command that prints it?
fn has_line(pane: &str, text: &str) -> bool {
    pane.lines()
        .any(|l| l.trim_end().ends_with(text) && !l.contains("echo"))
}

/// The status the shell echoed after potroll ended ("potroll-exit=N"; the typed command's
/// own "potroll-exit=$?" does not count).
fn exit_status(pane: &str) -> Option<u32> {
    pane.match_indices("potroll-exit=").find_map(|(at, m)| {
        let digits: String = pane[at + m.len()..]
            .chars()
            .take_while(char::is_ascii_digit)
            .collect();
        digits.parse().ok()
    })
}

fn tmux_present() -> bool {
    Command::new("tmux")
        .arg("-V")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// A tmux server with an 80×24 shell pane running `potroll tui samples/vase.obj` with a
/// fresh session file and export folder; returns them too.
fn start(
    tag: &str,
    socket: &str,
) -> (
    Tmux,
    std::path::PathBuf,
    std::path::PathBuf,
    std::path::PathBuf,
) {
    start_with(tag, socket, "", |_| {})
}

/// A tmux session on its own socket running a plain shell (80 × 24), at its prompt: potroll
/// runs in it so that the shell shows again after.
fn shell(socket: &str) -> Tmux {
    let tmux = Tmux {
        socket: format!("potroll-test-{}-{socket}", std::process::id()),
    };
    let started = tmux.run(&[
        "new-session",
        "-d",
        "-s",
        "t",
        "-x",
        "80",
        "-y",
        "24",
        "env",
        "PS1=$ ",
        "TERM=xterm-256color",
        "sh",
    ]);
    assert!(started.status.success(), "{started:?}");
    tmux.wait(10, "the shell prompt", |p| p.contains('$'));
    tmux
}

/// [`start`] with `extra` options after the model, `before(dir)` run before potroll starts.
fn start_with(
    tag: &str,
    socket: &str,
    extra: &str,
    before: impl FnOnce(&std::path::Path),
) -> (
    Tmux,
    std::path::PathBuf,
    std::path::PathBuf,
    std::path::PathBuf,
) {
    let dir = temp_dir(tag);
    let out = dir.join("out");
    let session = dir.join("vase.potroll.toml");
    let model = root().join("samples/vase.obj");
    let tmux = shell(socket);
    before(&dir);
    let cmd = format!(
        "{} tui {} --session {} -o {} {extra}; echo potroll-exit=$?",
        env!("CARGO_BIN_EXE_potroll"),
        model.display(),
        session.display(),
        out.display()
    );
    tmux.keys(&[&cmd, "Enter"]);
    (tmux, dir, session, out)
}

/// Waits until the TUI shows the curve and the table; returns the pane.
fn wait_for_tui(tmux: &Tmux) -> String {
    tmux.wait(60, "the curve and the table", |p| {
        p.contains("gradient curve") && p.contains("fragments") && p.contains('⣿')
    })
}

/// Is the pane's terminal back in cooked mode with echo? (Asks the shell.)
fn tty_cooked(tmux: &Tmux) -> bool {
    tmux.keys(&[
        "case \"$(stty -a)\" in *-icanon*|*-echo\\ *) echo tty-raw;; *) echo tty-cooked;; esac",
        "Enter",
    ]);
    let tty = tmux.wait(10, "the tty check", |p| {
        has_line(p, "tty-raw") || has_line(p, "tty-cooked")
    });
    has_line(&tty, "tty-cooked")
}

/// potroll exited with status 0, its alternate screen is gone and the terminal is back in
/// cooked mode with echo.
fn assert_ended_cleanly(tmux: &Tmux, ended: &str) {
    assert_eq!(exit_status(ended), Some(0), "exit status 0: {ended}");
    assert!(
        !ended.contains("gradient curve"),
        "the alternate screen is gone: {ended}"
    );
    assert!(tty_cooked(tmux));
}

#[test]
fn sigterm_ends_the_tui_cleanly() {
    if !tmux_present() {
        potroll::util::test_support::skip(
            "tmux is not installed (apt-get install tmux to run this test)",
        );
        return;
    }
    let (tmux, dir, _, _) = start("tui-term", "b");
    wait_for_tui(&tmux);
    let shell = String::from_utf8_lossy(
        &tmux
            .run(&["display", "-p", "-t", "t", "#{pane_pid}"])
            .stdout,
    )
    .trim()
    .to_string();
    let ps = Command::new("ps")
        .args(["-o", "pid=", "--ppid", &shell])
        .output()
        .unwrap();
    let pid = String::from_utf8_lossy(&ps.stdout).trim().to_string();
    assert!(!pid.is_empty(), "potroll runs under the shell {shell}");
    assert!(
        Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .unwrap()
            .success()
    );
    let ended = tmux.wait(10, "potroll to end", |p| exit_status(p).is_some());
    assert_ended_cleanly(&tmux, &ended);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tui_in_tmux_tunes_exports_and_restores_the_terminal() {
    if !tmux_present() {
        potroll::util::test_support::skip(
            "tmux is not installed (apt-get install tmux to run this test)",
        );
        return;
    }
    let (tmux, dir, session, out) = start("tui-tmux", "a");
    let first = wait_for_tui(&tmux);
    assert!(first.contains("vase.obj"), "{first}");
    let eps0 = epsilon(&first).expect("ε in the header");
    assert!(!session.exists(), "nothing is saved before a change");

    tmux.keys(&["+"]);
    let after_eps = tmux.wait(10, "ε to change", |p| {
        epsilon(p).is_some_and(|e| e != eps0)
    });
    let eps1 = epsilon(&after_eps).unwrap();
    let saved = std::fs::read_to_string(&session).expect("the session is saved on a change");
    let threshold: f64 = saved
        .lines()
        .find_map(|l| l.strip_prefix("threshold = "))
        .expect("the session holds ε")
        .parse()
        .unwrap();
    assert_eq!(
        format!("{threshold:.3}"),
        eps1,
        "the session holds the ε shown"
    );
    assert!(saved.contains("model = \"vase.obj\""), "{saved}");

    tmux.keys(&["]"]);
    let start = Instant::now();
    while std::fs::read_to_string(&session).unwrap() == saved {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "`]` changes the session: {}",
            tmux.pane()
        );
        std::thread::sleep(Duration::from_millis(100));
    }

    tmux.keys(&["e"]);
    let exported = tmux.wait(60, "the export message", |p| p.contains("vase.potroll.svg"));
    let last = exported
        .lines()
        .rfind(|l| !l.trim().is_empty())
        .unwrap_or("");
    assert!(
        last.contains("vase.potroll.svg"),
        "the paths are on the bottom line: {exported}"
    );
    for name in [
        "vase.potroll.svg",
        "vase.potroll.png",
        "vase.potroll.json",
        "vase.potroll.obj",
        "vase.potroll.toml",
    ] {
        let p = out.join(name);
        assert!(
            p.metadata().is_ok_and(|m| m.len() > 0),
            "{} was written",
            p.display()
        );
    }

    // The session file reproduces the TUI's export: `unroll --session` gives the same SVG.
    let again = dir.join("again");
    let cli = potroll(&[
        "unroll",
        root().join("samples/vase.obj").to_str().unwrap(),
        "--session",
        session.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
        "-q",
    ]);
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    assert!(
        std::fs::read(out.join("vase.potroll.svg")).unwrap()
            == std::fs::read(again.join("vase.potroll.svg")).unwrap(),
        "unroll --session reproduces the TUI's SVG byte for byte"
    );

    // Quit (a second q confirms if the TUI asks first).
    tmux.keys(&["q"]);
    let start = Instant::now();
    let mut asked_again = false;
    let ended = loop {
        let p = tmux.pane();
        if exit_status(&p).is_some() {
            break p;
        }
        if !asked_again && start.elapsed() > Duration::from_secs(2) {
            tmux.keys(&["q"]);
            asked_again = true;
        }
        assert!(
            start.elapsed() < Duration::from_secs(15),
            "potroll did not quit: {p}"
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_ended_cleanly(&tmux, &ended);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tui_refuses_a_missing_model_before_taking_the_terminal() {
    let dir = temp_dir("tui-missing");
    let missing = dir.join("nope.obj");
    let out = potroll(&["tui", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.obj"));
    // `potroll MODEL` is the same command.
    let out = potroll(&[missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    // A word that is no model and no command is a usage error.
    let out = potroll(&["frobnicate"]);
    assert_eq!(out.status.code(), Some(2));
    let out = potroll(&["tui", "x.obj", "--theme", "no-such-theme"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("high-contrast"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_lost_terminal_ends_the_tui() {
    if !tmux_present() {
        potroll::util::test_support::skip(
            "tmux is not installed (apt-get install tmux to run this test)",
        );
        return;
    }
    // Killing tmux closes the terminal under the TUI (as a dropped ssh session does): it must
    // end, not live on reading a dead terminal.
    let (tmux, dir, session, _) = start("tui-lost", "c");
    wait_for_tui(&tmux);
    let alive = || {
        Command::new("pgrep")
            .arg("-f")
            .arg(session.to_str().unwrap())
            .output()
            .is_ok_and(|o| o.status.success())
    };
    assert!(alive(), "potroll runs");
    let _ = tmux.run(&["kill-server"]);
    let start = Instant::now();
    while alive() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "potroll still runs 10 s after its terminal went away"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn options_on_the_command_line_win_over_a_restored_session() {
    if !tmux_present() {
        potroll::util::test_support::skip(
            "tmux is not installed (apt-get install tmux to run this test)",
        );
        return;
    }
    // A session file as the TUI writes it (the parameters not named keep their defaults).
    let save = |dir: &std::path::Path| {
        std::fs::write(
            dir.join("vase.potroll.toml"),
            "potroll = \"0.1.0\"\nmodel = \"vase.obj\"\n\n[params]\nthreshold = 0.3\n",
        )
        .unwrap();
    };
    // The session's ε when the command line names none …
    let (tmux, dir, _, _) = start_with("tui-restore", "d", "", save);
    assert_eq!(epsilon(&wait_for_tui(&tmux)).as_deref(), Some("0.300"));
    tmux.keys(&["q"]);
    tmux.wait(10, "potroll to end", |p| exit_status(p).is_some());
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
    // … and the command line's when it does.
    let (tmux, dir, _, _) = start_with("tui-override", "e", "--threshold 0.45", save);
    assert_eq!(epsilon(&wait_for_tui(&tmux)).as_deref(), Some("0.450"));
    tmux.keys(&["q"]);
    let ended = tmux.wait(10, "potroll to end", |p| exit_status(p).is_some());
    assert_ended_cleanly(&tmux, &ended);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn by_default_the_tui_writes_nothing_beside_the_model_and_autosaves_in_the_state_folder() {
    if !tmux_present() {
        potroll::util::test_support::skip(
            "tmux is not installed (apt-get install tmux to run this test)",
        );
        return;
    }
    let dir = temp_dir("tui-default-places");
    let models = dir.join("models");
    let state = dir.join("state");
    std::fs::create_dir_all(&models).unwrap();
    for f in ["vase.obj", "vase.mtl", "vase.png"] {
        std::fs::copy(root().join("samples").join(f), models.join(f)).unwrap();
    }
    let before = names(&models);
    let tmux = shell("places");
    let cmd = format!(
        "XDG_STATE_HOME={} {} tui {}; echo potroll-exit=$?",
        state.display(),
        env!("CARGO_BIN_EXE_potroll"),
        models.join("vase.obj").display()
    );
    tmux.keys(&[&cmd, "Enter"]);
    wait_for_tui(&tmux);
    tmux.keys(&["+"]);
    let sessions = state.join("potroll/sessions");
    let start = Instant::now();
    while !sessions.is_dir() || names(&sessions).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "a key autosaves the session under {}: {}",
            sessions.display(),
            tmux.pane()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    tmux.keys(&["q"]);
    let asked = tmux.wait(10, "potroll to end or ask", |p| {
        exit_status(p).is_some() || p.contains("press q again")
    });
    if exit_status(&asked).is_none() {
        tmux.keys(&["q"]);
    }
    tmux.wait(10, "potroll to end", |p| exit_status(p).is_some());
    assert_eq!(
        names(&models),
        before,
        "nothing was written beside the model"
    );
    let saved = names(&sessions);
    assert!(
        saved.len() == 1 && saved[0].starts_with("vase-") && saved[0].ends_with(".toml"),
        "{saved:?}"
    );
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}
