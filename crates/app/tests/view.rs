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

/// Starts Xvfb on the first free display from a number of this process's own, or None (with
/// the reason printed) where it is not installed and CI is not set.
fn xvfb() -> Option<Xvfb> {
    if Command::new("Xvfb").arg("-help").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "Xvfb is not installed (apt-get install xvfb): the viewer's tests need it under CI"
        );
        eprintln!("skipped: Xvfb is not installed (apt-get install xvfb)");
        return None;
    }
    let base = 100 + std::process::id() % 400;
    for n in base..base + 50 {
        if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
            continue;
        }
        let mut child = Command::new("Xvfb")
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                "1280x1024x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start Xvfb");
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(10) {
            if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
                return Some(Xvfb {
                    child,
                    display: format!(":{n}"),
                });
            }
            if let Ok(Some(_)) = child.try_wait() {
                break; // taken by another server: the next number
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = child.kill();
        let _ = child.wait();
    }
    panic!("could not start Xvfb on any display from :{base}");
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
