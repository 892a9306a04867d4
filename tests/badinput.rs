//! The bad-input catalogue: broken models, files and options, each generated here into a
//! temporary folder and given to `potroll unroll`. For every case: the exit code (1 bad
//! input, 2 bad usage), exactly one line on stderr naming the file (or the option) and the
//! problem, no panic, no new file and no temporary file in the output folder, and an earlier
//! good output of the same name left byte for byte as it was. Texture defects are not fatal:
//! the geometry is fine, so the rollout is written plain with one warning naming the texture.

mod common;
use common::*;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// A small textured pot (12 × 8 quads of a wavy cylinder, in mm) as OBJ text.
fn pot_obj(mtl: Option<&str>) -> String {
    let (nu, nv) = (12, 8);
    let mut s = String::new();
    if let Some(m) = mtl {
        s += &format!("mtllib {m}\nusemtl glaze\n");
    }
    for j in 0..nv {
        let t = j as f64 / (nv - 1) as f64;
        let r = 20.0 + 6.0 * (3.0 * t).sin();
        for i in 0..nu {
            let a = std::f64::consts::TAU * i as f64 / nu as f64;
            s += &format!("v {:.4} {:.4} {:.4}\n", r * a.cos(), 60.0 * t, r * a.sin());
        }
    }
    for j in 0..nv {
        for i in 0..=nu {
            s += &format!(
                "vt {:.4} {:.4}\n",
                i as f64 / nu as f64,
                j as f64 / (nv - 1) as f64
            );
        }
    }
    for j in 0..nv - 1 {
        for i in 0..nu {
            let v = |i: usize, j: usize| j * nu + i % nu + 1;
            let t = |i: usize, j: usize| j * (nu + 1) + i + 1;
            let c = |i, j| format!("{}/{}", v(i, j), t(i, j));
            s += &format!("f {} {} {}\n", c(i, j), c(i + 1, j + 1), c(i + 1, j));
            s += &format!("f {} {} {}\n", c(i, j), c(i, j + 1), c(i + 1, j + 1));
        }
    }
    s
}

/// The outputs of a good run of the pot (name → bytes), made once.
fn good_outputs() -> &'static Vec<(String, Vec<u8>)> {
    static GOOD: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    GOOD.get_or_init(|| {
        let dir = temp_dir("bad-good");
        std::fs::write(dir.join("pot.obj"), pot_obj(None)).unwrap();
        let out = potroll(&[
            "unroll",
            "-q",
            dir.join("pot.obj").to_str().unwrap(),
            "-o",
            dir.join("out").to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut v: Vec<_> = names(&dir.join("out"))
            .into_iter()
            .map(|n| {
                let b = std::fs::read(dir.join("out").join(&n)).unwrap();
                (n.replacen("pot", "", 1), b)
            })
            .collect();
        v.sort();
        v
    })
}

/// Lays the good outputs in `out` as if a good run of a model of stem `stem` had made them.
fn lay_good_outputs(out: &Path, stem: &str) -> Vec<(PathBuf, Vec<u8>)> {
    std::fs::create_dir_all(out).unwrap();
    good_outputs()
        .iter()
        .map(|(suffix, bytes)| {
            let p = out.join(format!("{stem}{suffix}"));
            std::fs::write(&p, bytes).unwrap();
            (p, bytes.clone())
        })
        .collect()
}

use potroll::util::test_support::glb;

/// A one-triangle GLB whose index buffer is `indices` and positions `pos`.
fn tri_glb(pos: [f32; 9], indices: [u16; 3], extra: serde_json::Value) -> Vec<u8> {
    let mut bin: Vec<u8> = pos.iter().flat_map(|f| f.to_le_bytes()).collect();
    bin.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let mut doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6}
        ],
        "buffers": [{"byteLength": 42}],
    });
    if let (Some(d), Some(e)) = (doc.as_object_mut(), extra.as_object()) {
        for (k, v) in e {
            d.insert(k.clone(), v.clone());
        }
    }
    glb(&doc, &bin)
}

const TRI: [f32; 9] = [0., 0., 0., 10., 0., 0., 0., 10., 0.];

/// A binary little-endian PLY of `verts` (x y z float) and triangles.
fn ply(verts: &[[f32; 3]], faces: &[[i32; 3]]) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        verts.len(),
        faces.len()
    )
    .into_bytes();
    for v in verts {
        for c in v {
            b.extend(c.to_le_bytes());
        }
    }
    for f in faces {
        b.push(3);
        for i in f {
            b.extend(i.to_le_bytes());
        }
    }
    b
}

/// What a case must end with.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Want {
    /// Exit 1, one line on stderr.
    Input,
    /// Exit 2, one line on stderr.
    Usage,
    /// Exit 0 with the outputs written and one warning line naming the texture.
    Warning,
}

struct Case {
    name: &'static str,
    /// The model file name (relative to the case folder) and its bytes; `None` bytes: not
    /// created.
    model: OsString,
    bytes: Option<Vec<u8>>,
    /// Side files: (name, bytes).
    side: Vec<(&'static str, Vec<u8>)>,
    /// Extra options.
    args: Vec<&'static str>,
    want: Want,
    /// Text the stderr line must hold (besides the file name for input errors).
    says: &'static str,
}

fn case(
    name: &'static str,
    model: &str,
    bytes: impl Into<Vec<u8>>,
    want: Want,
    says: &'static str,
) -> Case {
    Case {
        name,
        model: model.into(),
        bytes: Some(bytes.into()),
        side: Vec::new(),
        args: Vec::new(),
        want,
        says,
    }
}

fn catalogue() -> Vec<Case> {
    let pot = pot_obj(None);
    // Cut in the middle of the vertex list: what is left has no faces.
    let cut_at = pot.len() / 5;
    let good_ply = ply(&[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]], &[[0, 1, 2]]);
    let good_glb = tri_glb(TRI, [0, 1, 2], serde_json::json!({}));
    let mtl = "newmtl glaze\nKd 1 1 1\nmap_Kd tex.png\n";
    let textured = pot_obj(Some("pot.mtl"));
    let huge_png = {
        let img = image::GrayImage::new(20000, 20000);
        let mut c = std::io::Cursor::new(Vec::new());
        img.write_to(&mut c, image::ImageFormat::Png).unwrap();
        c.into_inner()
    };
    let with_tex = |name, png: Option<Vec<u8>>, says| {
        let mut c = case(name, "pot.obj", textured.clone(), Want::Warning, says);
        c.side.push(("pot.mtl", mtl.as_bytes().to_vec()));
        if let Some(p) = png {
            c.side.push(("tex.png", p));
        }
        c
    };
    let mut nan_ply = good_ply.clone();
    let at = nan_ply.len() - 13 - 4;
    nan_ply[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    let usage = |name, args: Vec<&'static str>, says| {
        let mut c = case(name, "pot.obj", pot.clone(), Want::Usage, says);
        c.args = args;
        c
    };
    let mut v = vec![
        case("empty OBJ", "empty.obj", "", Want::Input, "no triangles"),
        case("empty PLY", "empty.ply", "", Want::Input, "not a readable PLY"),
        case("empty GLB", "empty.glb", "", Want::Input, "not a valid glTF"),
        case("truncated OBJ", "cut.obj", &pot.as_bytes()[..cut_at], Want::Input, "not a readable OBJ"),
        case("truncated PLY", "cut.ply", &good_ply[..good_ply.len() - 5], Want::Input, "not a readable PLY"),
        case("truncated GLB", "cut.glb", &good_glb[..good_glb.len() - 9], Want::Input, "truncated"),
        case("NaN coordinate (OBJ)", "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", Want::Input, "non-finite"),
        case("infinite coordinate (OBJ)", "inf.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n", Want::Input, "non-finite"),
        case("NaN coordinate (PLY)", "nan.ply", nan_ply, Want::Input, "non-finite"),
        case(
            "infinite coordinate (GLB)",
            "inf.glb",
            tri_glb([0., 0., 0., f32::INFINITY, 0., 0., 0., 1., 0.], [0, 1, 2], serde_json::json!({})),
            Want::Input,
            "non-finite",
        ),
        case("face index out of range (OBJ)", "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", Want::Input, "does not exist"),
        case(
            "face index out of range (PLY)",
            "range.ply",
            ply(&[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]], &[[0, 1, 7]]),
            Want::Input,
            "only 3 vertices",
        ),
        case("face index out of range (GLB)", "range.glb", tri_glb(TRI, [0, 1, 7], serde_json::json!({})), Want::Input, "out of range"),
        case("negative face index (OBJ)", "neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n", Want::Input, "does not exist"),
        case("face with no vertices (OBJ)", "novert.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf\n", Want::Input, "invalid polygon"),
        case(
            "face with no vertices (PLY)",
            "novert.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0\n".to_vec(),
            Want::Input,
            "no triangles",
        ),
        case("points with no faces (OBJ)", "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n", Want::Input, "no triangles"),
        case("points with no faces (PLY)", "points.ply", ply(&[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]], &[]), Want::Input, "no triangles"),
        case(
            "only zero-area triangles",
            "flat.obj",
            "v 0 0 0\nv 1 1 1\nv 2 2 2\nv 0 0 0\nf 1 2 3\nf 1 4 2\nf 3 3 3\n",
            Want::Input,
            "area",
        ),
        case("binary garbage as GLB", "junk.glb", (0..4000u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect::<Vec<u8>>(), Want::Input, "glTF"),
        case(
            "unknown required glTF extension",
            "basisu.glb",
            tri_glb(TRI, [0, 1, 2], serde_json::json!({"extensionsRequired": ["KHR_texture_basisu"], "extensionsUsed": ["KHR_texture_basisu"]})),
            Want::Input,
            "KHR_texture_basisu",
        ),
        case(
            "PLY header claiming 4 billion vertices",
            "huge.ply",
            b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec(),
            Want::Input,
            "--max-memory",
        ),
        case("unsupported format", "pot.stl", "solid x\nendsolid x\n", Want::Input, "unsupported model format"),
        with_tex("missing texture", None, "tex.png"),
        with_tex("corrupt texture", Some(b"\x89PNG\r\n\x1a\n garbage".to_vec()), "tex.png"),
        with_tex("20000 x 20000 texture", Some(huge_png), "20000×20000"),
        usage("ε above 1", vec!["--threshold", "1.5"], "--threshold"),
        usage("ε below 0", vec!["--threshold=-0.2"], "--threshold"),
        usage("ε not a number", vec!["--threshold", "lots"], "--threshold"),
        usage("negative gap", vec!["--gap=-5"], "--gap"),
        usage("min band past 50 %", vec!["--min-band", "60"], "--min-band"),
        usage("dpi 0", vec!["--dpi", "0"], "--dpi"),
        usage("view px too small", vec!["--view-px", "4"], "--view-px"),
        usage("scale 1:0", vec!["--scale", "1:0"], "--scale"),
        usage("max memory not a size", vec!["--max-memory", "plenty"], "--max-memory"),
        usage("merge not a pair", vec!["--merge", "2"], "--merge"),
    ];
    let mut small = case(
        "model over --max-memory",
        "pot.obj",
        pot.clone(),
        Want::Input,
        "--max-memory limit of 1000 bytes",
    );
    small.args = vec!["--max-memory", "1000"];
    v.push(small);
    let mut missing = case(
        "file that does not exist",
        "missing.obj",
        "",
        Want::Input,
        "missing.obj: no such file",
    );
    missing.bytes = None;
    v.push(missing);
    // A model name that is not UTF-8 (Linux file names are bytes).
    use std::os::unix::ffi::OsStringExt;
    let mut raw = case(
        "non-UTF-8 file name",
        "x",
        "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
        Want::Input,
        "non-finite",
    );
    raw.model = OsString::from_vec(b"caf\xe9-\xff.obj".to_vec());
    v.push(raw);
    v
}

/// Runs potroll with `args`, the model path given as an OsString.
fn run(args: &[OsString]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_potroll"))
        .args(args)
        .output()
        .expect("run potroll")
}

/// Checks the one stderr line of a failed run.
fn one_line(name: &str, stderr: &str, says: &str, file: Option<&str>) {
    assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{name}: want one line, got {stderr:?}");
    assert!(
        lines[0].starts_with("potroll: error: ") || lines[0].starts_with("error: "),
        "{name}: {stderr}"
    );
    assert!(lines[0].contains(says), "{name}: {stderr:?} lacks {says:?}");
    // One wording for every I/O error (see `potroll::error::io_message`).
    assert!(!lines[0].contains("(os error"), "{name}: {stderr:?}");
    if let Some(f) = file {
        assert!(
            lines[0].contains(f),
            "{name}: {stderr:?} does not name {f:?}"
        );
    }
}

#[test]
fn every_case_of_the_catalogue() {
    let cases = catalogue();
    assert!(cases.len() >= 25, "{}", cases.len());
    let mut seen = Vec::new();
    let mut failed = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let r = std::panic::catch_unwind(|| run_case(k, c));
        match r {
            Ok(line) => seen.push(format!("{} → {line}", c.name)),
            Err(e) => failed.push(format!(
                "{}: {}",
                c.name,
                e.downcast_ref::<String>().cloned().unwrap_or_default()
            )),
        }
    }
    // The catalogue, for the record (`cargo test -- --nocapture`).
    for s in &seen {
        println!("{s}");
    }
    assert!(
        failed.is_empty(),
        "{} cases failed:\n{}",
        failed.len(),
        failed.join("\n")
    );
}

/// Runs case number `k`, checks it, and returns its last stderr line.
fn run_case(k: usize, c: &Case) -> String {
    {
        let dir = temp_dir(&format!("bad-{k}"));
        let model = dir.join(&c.model);
        if let Some(b) = &c.bytes {
            std::fs::write(&model, b).unwrap();
        }
        for (n, b) in &c.side {
            std::fs::write(dir.join(n), b).unwrap();
        }
        let out = dir.join("out");
        let stem = Path::new(&c.model)
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let before = lay_good_outputs(&out, &stem);
        let mut args: Vec<OsString> = vec!["unroll".into()];
        if c.want != Want::Warning {
            args.push("-q".into());
        }
        args.push(model.clone().into());
        args.push("-o".into());
        args.push(out.clone().into());
        args.extend(c.args.iter().map(OsString::from));
        let r = run(&args);
        let stderr = String::from_utf8_lossy(&r.stderr).into_owned();
        let shown = model.to_string_lossy().into_owned();
        match c.want {
            Want::Input => {
                assert_eq!(r.status.code(), Some(1), "{}: {stderr}", c.name);
                one_line(c.name, &stderr, c.says, Some(&shown));
            }
            Want::Usage => {
                assert_eq!(r.status.code(), Some(2), "{}: {stderr}", c.name);
                one_line(c.name, &stderr, c.says, None);
            }
            Want::Warning => {
                assert_eq!(r.status.code(), Some(0), "{}: {stderr}", c.name);
                assert!(!stderr.contains("panicked"), "{}: {stderr}", c.name);
                let warnings: Vec<&str> =
                    stderr.lines().filter(|l| l.contains("warning")).collect();
                assert!(
                    warnings.iter().any(|l| l.contains(c.says)),
                    "{}: no warning naming {:?}: {stderr}",
                    c.name,
                    c.says
                );
            }
        }
        // Nothing new in the output folder, no temporary file left.
        let mut want_names: Vec<String> = before
            .iter()
            .map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        want_names.sort();
        assert_eq!(
            names(&out),
            want_names,
            "{}: the output folder changed",
            c.name
        );
        if c.want != Want::Warning {
            for (p, bytes) in &before {
                assert_eq!(
                    &std::fs::read(p).unwrap(),
                    bytes,
                    "{}: {} was touched",
                    c.name,
                    p.display()
                );
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
        stderr.lines().last().unwrap_or("").to_string()
    }
}

#[test]
fn a_folder_given_as_the_model() {
    let dir = temp_dir("bad-folder");
    let model = dir.join("pot.obj");
    std::fs::create_dir_all(&model).unwrap();
    let out = dir.join("out");
    let before = lay_good_outputs(&out, "pot");
    for cmd in [&["unroll", "-q"][..], &["curve"], &["tui"]] {
        let r = potroll(&[cmd, &[model.to_str().unwrap()]].concat());
        let cmd = cmd[0];
        assert_eq!(r.status.code(), Some(1), "{cmd}");
        one_line(
            cmd,
            &String::from_utf8_lossy(&r.stderr),
            // `unroll` takes folders of models ("a folder with no model files"); the others
            // say the model "is a folder".
            "folder",
            Some(model.to_str().unwrap()),
        );
    }
    for (p, b) in before {
        assert_eq!(std::fs::read(p).unwrap(), b);
    }
}

/// A named pipe as the model, as `potroll unroll <(gunzip -c pot.obj.gz)` gives (`/dev/fd/63`,
/// no extension) or one made with `mkfifo pot.obj`: refused at once in one line, never
/// opened (nobody writes to these pipes, so opening one would wait for ever), by every
/// command that takes a model.
#[test]
fn a_named_pipe_given_as_the_model_is_refused_at_once() {
    let dir = temp_dir("bad-fifo");
    for name in ["pot.obj", "63"] {
        let fifo = dir.join(name);
        match Command::new("mkfifo").arg(&fifo).output() {
            Ok(o) if o.status.success() => {}
            other => {
                potroll::util::test_support::skip(&format!(
                    "cannot make a named pipe with mkfifo ({other:?}): pipe case not run"
                ));
                return;
            }
        }
        let path = fifo.to_str().unwrap();
        for cmd in [&["unroll"][..], &["curve"], &["tui"], &[]] {
            let args = [cmd, &[path]].concat();
            let mut child = Command::new(env!("CARGO_BIN_EXE_potroll"))
                .args(&args)
                .stdin(std::process::Stdio::null())
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("run potroll");
            let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
            while child.try_wait().unwrap().is_none() {
                if std::time::Instant::now() > deadline {
                    let _ = child.kill();
                    let _ = child.wait();
                    panic!("{args:?}: still running after 30 s (waiting on the pipe?)");
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            let r = child.wait_with_output().unwrap();
            assert_eq!(r.status.code(), Some(1), "{args:?}");
            one_line(
                &format!("{args:?}"),
                &String::from_utf8_lossy(&r.stderr),
                ": a pipe, not a model file; save it to a .obj",
                Some(path),
            );
        }
    }
    assert_eq!(names(&dir), vec!["63", "pot.obj"], "nothing written");
}

/// An output folder that cannot be created: as root, permissions do not stop a write, so the
/// folder is asked for under a regular file (the system refuses with ENOTDIR, which potroll
/// words as every I/O error: lower-case, without "(os error 20)").
#[test]
fn an_unwritable_output_folder() {
    let dir = temp_dir("bad-unwritable");
    std::fs::write(dir.join("pot.obj"), pot_obj(None)).unwrap();
    std::fs::write(dir.join("file"), b"x").unwrap();
    let out = dir.join("file/out");
    let r = potroll(&[
        "unroll",
        "-q",
        dir.join("pot.obj").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(1));
    one_line(
        "unwritable",
        &String::from_utf8_lossy(&r.stderr),
        "file/out: a part of the path is not a folder",
        Some(out.to_str().unwrap()),
    );
    assert_eq!(names(&dir), vec!["file", "pot.obj"]);
}

/// A full disk, for real: a 512 kB tmpfs filled to its last few kB (needs root and mount;
/// skipped with a reason otherwise). The earlier outputs there stay as they were.
#[test]
fn a_full_disk() {
    let dir = temp_dir("bad-full");
    std::fs::write(dir.join("pot.obj"), pot_obj(None)).unwrap();
    let mnt = dir.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    let m = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=512k", "tmpfs"])
        .arg(&mnt)
        .output();
    if !m.as_ref().is_ok_and(|o| o.status.success()) {
        potroll::util::test_support::skip(
            "cannot mount a small tmpfs here (not root?): full-disk case not run",
        );
        return;
    }
    let result = std::panic::catch_unwind(|| {
        let before = lay_good_outputs(&mnt, "pot");
        // Fill what is left but 8 kB.
        let used: usize = before.iter().map(|(_, b)| b.len()).sum();
        let fill = (512 * 1024usize).saturating_sub(used + 8 * 1024 + 16 * 1024);
        let _ = std::fs::write(mnt.join("filler"), vec![7u8; fill]);
        let r = potroll(&[
            "unroll",
            "-q",
            dir.join("pot.obj").to_str().unwrap(),
            "-o",
            mnt.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&r.stderr).into_owned();
        assert_eq!(r.status.code(), Some(1), "{stderr}");
        one_line(
            "full disk",
            &stderr,
            ": no space left on the device",
            Some(mnt.to_str().unwrap()),
        );
        let mut want: Vec<String> = before
            .iter()
            .map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned())
            .chain(["filler".to_string()])
            .collect();
        want.sort();
        assert_eq!(names(&mnt), want, "temporary files left behind");
        for (p, b) in before {
            assert_eq!(std::fs::read(p).unwrap(), b);
        }
    });
    let _ = Command::new("umount").arg(&mnt).output();
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
}

/// `potroll tui BAD` in a real terminal (tmux): it ends with exit 1 and the error, and the
/// terminal is left in cooked mode (`stty` shows `icanon echo`, not `-icanon -echo`), both
/// for what is refused before the screen is taken (a missing file, a folder, a model over
/// `--max-memory`) and for what only loading finds (a NaN coordinate). Skipped without tmux.
#[test]
fn the_tui_on_bad_input_leaves_the_terminal_cooked() {
    if Command::new("tmux").arg("-V").output().is_err() {
        potroll::util::test_support::skip("tmux is not installed: TUI bad-input case not run");
        return;
    }
    let dir = temp_dir("bad-tui");
    std::fs::write(
        dir.join("nan.obj"),
        "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(dir.join("pot.obj"), pot_obj(None)).unwrap();
    std::fs::create_dir_all(dir.join("folder.obj")).unwrap();
    // One tmux server per case (a socket of its own), so that one ending does not race the
    // next one starting.
    let socket = std::cell::Cell::new(0usize);
    let tmux = |args: &[&str]| {
        Command::new("tmux")
            .arg("-L")
            .arg(format!(
                "potroll-bad-{}-{}",
                std::process::id(),
                socket.get()
            ))
            .args(args)
            .output()
            .expect("tmux")
    };
    let cases = [
        ("nan.obj", ""),
        ("missing.obj", ""),
        ("folder.obj", ""),
        ("pot.obj", " --max-memory 1k"),
    ];
    for (k, (model, opts)) in cases.iter().enumerate() {
        socket.set(k);
        let started = tmux(&[
            "new-session",
            "-d",
            "-s",
            "t",
            "-x",
            "100",
            "-y",
            "30",
            "env",
            "PS1=$ ",
            "TERM=xterm-256color",
            "sh",
        ]);
        assert!(
            started.status.success(),
            "{}",
            String::from_utf8_lossy(&started.stderr)
        );
        let report = dir.join(format!("stty-{k}.txt"));
        let line = format!(
            "{} tui {}{opts}; echo potroll-exit=$? > {}; stty -a >> {}",
            env!("CARGO_BIN_EXE_potroll"),
            dir.join(model).display(),
            report.display(),
            report.display()
        );
        tmux(&["send-keys", "-t", "t", &line, "Enter"]);
        let start = std::time::Instant::now();
        let text = loop {
            let t = std::fs::read_to_string(&report).unwrap_or_default();
            if t.contains("icanon") {
                break t;
            }
            if start.elapsed().as_secs() > 20 {
                let pane = tmux(&["capture-pane", "-p", "-t", "t"]);
                tmux(&["kill-server"]);
                panic!(
                    "{model}: no exit; pane:\n{}",
                    String::from_utf8_lossy(&pane.stdout)
                );
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        };
        let pane = String::from_utf8_lossy(&tmux(&["capture-pane", "-p", "-J", "-t", "t"]).stdout)
            .into_owned();
        tmux(&["kill-server"]);
        assert!(text.starts_with("potroll-exit=1"), "{model}: {text}");
        let words: Vec<&str> = text.split_whitespace().collect();
        assert!(
            words.contains(&"icanon") && words.contains(&"echo"),
            "{model}: raw mode left on: {text}"
        );
        assert!(
            pane.contains("potroll: error: ") && pane.contains(model),
            "{model}: {pane}"
        );
        assert!(!pane.contains("panicked"), "{model}: {pane}");
        let error_line = pane
            .lines()
            .find(|l| l.contains("potroll: error: "))
            .unwrap_or_default();
        assert_eq!(
            error_line.matches(*model).count(),
            1,
            "{model}: the error names the model once: {error_line}"
        );
    }
}
