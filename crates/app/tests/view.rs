//! `penumbra view` end to end, in a real window on a virtual X server (Xvfb): the screenshot
//! of `--frames N --screenshot FILE` against `render` of the same view, and the one-line
//! refusal without a display. Xvfb is started per test on a free display number; where it is
//! not installed the tests fail under CI=1 (`.ci/run` installs it) and are skipped elsewhere.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-view-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

/// A virtual X server, killed when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts Xvfb on a free display, or None (with the reason printed) where it is not installed
/// and CI is not set.
fn xvfb() -> Option<Xvfb> {
    if Command::new("Xvfb").arg("-help").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "Xvfb is not installed (apt-get install xvfb): the viewer's tests need it under CI"
        );
        eprintln!("skipped: Xvfb is not installed (apt-get install xvfb)");
        return None;
    }
    // Xvfb picks a free display itself and writes its number to stdout when it is ready
    // (`-displayfd`), so parallel tests never share a server.
    let mut child = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1280x1024x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start Xvfb");
    let mut line = String::new();
    if let Some(out) = child.stdout.take() {
        use std::io::BufRead;
        let _ = std::io::BufReader::new(out).read_line(&mut line);
    }
    let n: u32 = match line.trim().parse() {
        Ok(n) => n,
        Err(_) => {
            let _ = child.kill();
            panic!("Xvfb did not report a display (got {line:?})");
        }
    };
    Some(Xvfb {
        child,
        display: format!(":{n}"),
    })
}

fn penumbra(dir: &Path, display: Option<&str>, args: &[&str]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_penumbra"));
    c.args(args).current_dir(dir);
    c.env_remove("WAYLAND_DISPLAY");
    match display {
        Some(d) => c.env("DISPLAY", d),
        None => c.env_remove("DISPLAY"),
    };
    c.output().expect("run penumbra")
}

fn rgba(path: &Path) -> (u32, u32, Vec<u8>) {
    let img = image::open(path).expect("a PNG").to_rgba8();
    (img.width(), img.height(), img.into_raw())
}

/// The screenshot's 3D part is `render`'s image of the same view and size. The panel is
/// located by the JSON beside the screenshot (`viewport`: x, y, width, height in pixels; the
/// panel is the fixed-width column left of it).
#[test]
fn the_screenshot_matches_render() {
    let Some(x) = xvfb() else { return };
    let dir = tmpdir("shot");
    let out = penumbra(
        &dir,
        Some(&x.display),
        &[
            "view",
            "--scene",
            "default",
            "--technique",
            "shadow-map",
            "--frames",
            "10",
            "--screenshot",
            "v.png",
            "--width",
            "810",
            "--height",
            "300",
        ],
    );
    assert!(
        out.status.success(),
        "view failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("v.png.json")).expect("v.png.json"))
            .expect("json");
    let vp = &meta["viewport"];
    let get = |k: &str| vp[k].as_u64().expect("viewport field") as u32;
    let (vx, vy, vw, vh) = (get("x"), get("y"), get("width"), get("height"));
    let (w, h, shot) = rgba(&dir.join("v.png"));
    assert_eq!((w, h), (810, 300), "the window's size");
    assert_eq!(
        (vx, vy, vw, vh),
        (330, 0, 480, 300),
        "the panel is 330 px wide"
    );
    let mut crop = Vec::new();
    for y in vy..vy + vh {
        let row = ((y * w + vx) * 4) as usize;
        crop.extend_from_slice(&shot[row..row + (vw * 4) as usize]);
    }
    let r = penumbra(
        &dir,
        None,
        &[
            "render",
            "--scene",
            "default",
            "--technique",
            "shadow-map",
            "--width",
            "480",
            "--height",
            "300",
            "--out",
            "r.png",
        ],
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (rw, rh, reference) = rgba(&dir.join("r.png"));
    assert_eq!((rw, rh), (vw, vh));
    // The threshold: the same renderer at the same view draws the same picture; what
    // may differ is only how the canvas reached the PNG.
    let flip = penumbra_metrics::score::flip_mean(&reference, &crop, vw, vh);
    eprintln!("FLIP viewer vs render: {flip}");
    assert!(flip <= 0.02, "FLIP {flip}");
}

#[test]
fn without_a_display_it_says_so_in_one_line() {
    let dir = tmpdir("nodisplay");
    let out = penumbra(
        &dir,
        None,
        &["view", "--frames", "1", "--screenshot", "v.png"],
    );
    assert_ne!(out.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    assert!(lines[0].contains("DISPLAY") && lines[0].contains("WAYLAND_DISPLAY"));
    assert!(!lines[0].contains("panicked"));
    assert!(!dir.join("v.png").exists(), "no screenshot");
}

/// Runs `xdotool` with `args` on the test's display.
fn xdotool(display: &str, args: &[&str]) -> String {
    let out = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .output()
        .expect("run xdotool");
    assert!(
        out.status.success(),
        "xdotool {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The eye and target of a printed `[camera]` block.
fn camera(block: &[String]) -> ([f32; 3], [f32; 3]) {
    let vec = |key: &str| -> [f32; 3] {
        let line = block
            .iter()
            .find(|l| l.starts_with(key))
            .unwrap_or_else(|| panic!("{key} in {block:?}"));
        let inner = line
            .split('[')
            .nth(1)
            .and_then(|s| s.split(']').next())
            .expect("[x, y, z]");
        let v: Vec<f32> = inner
            .split(',')
            .map(|s| s.trim().parse().expect("a number"))
            .collect();
        [v[0], v[1], v[2]]
    };
    (vec("position"), vec("target"))
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Real window-system input through winit's event loop: xdotool drags across the view, rolls
/// the wheel and presses `P` (which prints the camera), and the printed cameras moved as the
/// controls say.
#[test]
fn window_input_moves_the_camera() {
    let Some(x) = xvfb() else { return };
    if Command::new("xdotool").arg("version").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "xdotool is not installed (apt-get install xdotool)"
        );
        eprintln!("skipped: xdotool is not installed");
        return;
    }
    let dir = tmpdir("input");
    let mut child = Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .args(["view", "--width", "810", "--height", "300"])
        .current_dir(&dir)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start the viewer");
    let stdout = child.stdout.take().expect("stdout");
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stdout)
            .lines()
            .map_while(Result::ok)
        {
            let _ = tx.send(line);
        }
    });
    let d = x.display.as_str();
    let win = xdotool(d, &["search", "--sync", "--name", "penumbra view"]);
    let win = win.lines().next().expect("the viewer's window").to_string();
    xdotool(d, &["windowfocus", "--sync", &win]);
    std::thread::sleep(Duration::from_millis(1500));
    // The view is x 330..810 of the window; drag from its middle 100 px to the right, in
    // steps a few frames apart (egui needs the press and the moves in different frames).
    let (x0, y0) = (570, 150);
    xdotool(
        d,
        &[
            "mousemove",
            "--window",
            &win,
            &x0.to_string(),
            &y0.to_string(),
        ],
    );
    std::thread::sleep(Duration::from_millis(300));
    xdotool(d, &["mousedown", "1"]);
    for i in 1..=10 {
        std::thread::sleep(Duration::from_millis(150));
        xdotool(
            d,
            &[
                "mousemove",
                "--window",
                &win,
                &(x0 + 10 * i).to_string(),
                &y0.to_string(),
            ],
        );
    }
    std::thread::sleep(Duration::from_millis(300));
    xdotool(d, &["mouseup", "1"]);
    std::thread::sleep(Duration::from_millis(300));
    xdotool(d, &["key", "--window", &win, "p"]);
    std::thread::sleep(Duration::from_millis(300));
    for _ in 0..3 {
        xdotool(d, &["click", "4"]);
        std::thread::sleep(Duration::from_millis(200));
    }
    xdotool(d, &["key", "--window", &win, "p"]);
    // Two [camera] blocks of 5 lines each.
    let mut blocks: Vec<Vec<String>> = Vec::new();
    let start = Instant::now();
    while blocks.iter().filter(|b| b.len() >= 5).count() < 2
        && start.elapsed() < Duration::from_secs(60)
    {
        if let Ok(line) = rx.recv_timeout(Duration::from_millis(200)) {
            if line.starts_with("[camera]") {
                blocks.push(Vec::new());
            } else if let Some(b) = blocks.last_mut() {
                b.push(line);
            }
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(blocks.len() >= 2, "two cameras printed, got {blocks:?}");
    // The scene's camera: eye (0, 3.2, 7.5), target (0, 0.6, 0).
    let (eye0, target0) = ([0.0, 3.2, 7.5], [0.0, 0.6, 0.0]);
    let (eye1, target1) = camera(&blocks[0]);
    let (eye2, target2) = camera(&blocks[1]);
    eprintln!("after the drag: eye {eye1:?}; after the wheel: eye {eye2:?}");
    // Orbiting keeps the target and the distance (to the printed 4 decimals).
    assert!(dist(target1, target0) < 1e-3, "the drag kept the target");
    assert!(
        (dist(eye1, target1) - dist(eye0, target0)).abs() < 2e-3,
        "and the distance"
    );
    // A drag to the right turns the eye about the up axis by up to 100 × 0.008 rad (egui
    // starts the drag after a few points): the eye goes round to -x here.
    let yaw = |e: [f32; 3], t: [f32; 3]| (e[0] - t[0]).atan2(e[2] - t[2]);
    let turned = yaw(eye1, target1) - yaw(eye0, target0);
    assert!((-0.85..-0.4).contains(&turned), "turned {turned} rad");
    // The wheel rolled towards the screen zooms in, along the same direction.
    assert!(dist(target2, target1) < 1e-3);
    assert!(
        dist(eye2, target2) < 0.9 * dist(eye1, target1),
        "the wheel zoomed in"
    );
}
