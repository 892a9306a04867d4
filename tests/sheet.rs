//! The publication sheet end to end: layers, paper sizes, scale choice, reproducibility, PDF,
//! and (when installed) Inkscape and poppler as real clients.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `potroll unroll samples/vase.obj` into a fresh folder with `extra` options.
fn unroll_vase(name: &str, extra: &[&str]) -> PathBuf {
    unroll_model(name, &root().join("samples/vase.obj"), extra)
}

/// Runs `potroll unroll MODEL` into a fresh folder with `extra` options.
fn unroll_model(name: &str, model: &Path, extra: &[&str]) -> PathBuf {
    let dir = temp_dir(name);
    unroll_ok(model, &dir, "512", extra);
    dir
}

fn svg_of(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("vase.potroll.svg")).unwrap()
}

fn attr<'a>(svg: &'a str, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let start = svg.find(&key).expect(name) + key.len();
    let len = svg[start..].find('"').expect("closing quote");
    &svg[start..start + len]
}

/// The layer names (`inkscape:label` of `inkscape:groupmode="layer"` groups), in order.
fn layers(svg: &str) -> Vec<String> {
    svg.match_indices("<g ")
        .filter_map(|(at, _)| {
            let tag = &svg[at..at + svg[at..].find('>').unwrap()];
            tag.contains("inkscape:groupmode=\"layer\"")
                .then(|| attr(tag, "inkscape:label").to_string())
        })
        .collect()
}

/// The first number after `key` in `text`.
fn number_after(text: &str, key: &str) -> f64 {
    let at = text.find(key).unwrap_or_else(|| panic!("{key} missing")) + key.len();
    text[at..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .find(|t| !t.is_empty())
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn the_sheet_has_its_layers_profile_and_title_block() {
    let dir = unroll_vase("sheet-layers", &["--date", "2026-03-31"]);
    let svg = svg_of(&dir);
    assert_eq!(
        layers(&svg),
        [
            "decoration",
            "linework",
            // Its sublayers, one per ink: the black paint filled, the red border lines
            // outlined.
            "black",
            "colour red",
            "outlines",
            "labels",
            "profile",
            "scale-bar",
            "title-block"
        ]
    );
    for id in [
        "profile-section",
        "profile-silhouette",
        "profile-axis",
        "profile-cuts",
    ] {
        assert!(svg.contains(&format!("id=\"{id}\"")), "{id} missing");
    }
    assert!(
        svg.contains("stroke-dasharray=\"6 1.5 0.6 1.5\""),
        "dash-dot axis"
    );
    // The vase: rim diameter 2 × 37 mm, widest 124 mm, height 180 mm (samples/vase.obj is
    // in mm).
    for text in [
        "<title>rim ø 74 mm</title>",
        "<title>max ø 124 mm</title>",
        "<title>H 180 mm</title>",
    ] {
        assert!(svg.contains(text), "{text} missing");
    }
    for text in ["vase.obj", "1:1", "2026-03-31", "ε", "0.1"] {
        assert!(
            svg.contains(&format!("<title>{text}")),
            "title block lacks {text}"
        );
    }
    // One fragment number per segment beside the profile, as in the rollout.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("vase.potroll.json")).unwrap())
            .unwrap();
    let n = json["segments"].as_array().unwrap().len();
    assert_eq!(svg.matches("id=\"profile-label-").count(), n);
    assert_eq!(svg.matches("id=\"label-").count(), n);
    // The report's sheet size is the SVG's.
    let w = attr(&svg, "width")
        .trim_end_matches("mm")
        .parse::<f64>()
        .unwrap();
    assert!((json["layout"]["width_mm"].as_f64().unwrap() - w).abs() < 1e-3);
    // The texts are words in a named font (over a white halo each), not paths.
    for text in ["rim ø 74 mm", "max ø 124 mm", "H 180 mm"] {
        assert!(svg.contains(&format!(">\n{text}\n</text>")), "{text}");
    }
    assert!(svg.contains("font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\""));
}

#[test]
fn the_same_inputs_and_date_give_the_same_bytes() {
    let opts = ["--date", "2026-12-13", "--pdf", "--paper", "A4"];
    let a = unroll_vase("sheet-repro-a", &opts);
    let b = unroll_vase("sheet-repro-b", &opts);
    for f in ["vase.potroll.svg", "vase.potroll.png", "vase.potroll.pdf"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs between two runs");
    }
    let c = unroll_vase("sheet-repro-c", &["--date", "2027-01-01", "--paper", "A4"]);
    assert_ne!(svg_of(&a), svg_of(&c), "the date is on the sheet");
}

#[test]
fn a4_and_a3_pick_the_largest_standard_scale_that_fits() {
    // The vase (180 mm tall; its four fragments for fidelity lay out ≈ 550 × 390 mm at 1:1)
    // fits A4 landscape neither at 1:1 nor at 1:2, nor at 1:2.5: at these 512 rows its top
    // fragment (neck and lip) is developed by arc length on a 2.8 rad sector (0.75 rad at
    // the default 1024 rows).
    let a4 = unroll_vase("sheet-a4", &["--paper", "A4", "--date", "2026-01-01"]);
    let svg = svg_of(&a4);
    assert_eq!(attr(&svg, "width"), "297mm");
    assert_eq!(attr(&svg, "height"), "210mm");
    assert!(
        svg.contains("<title>vase.obj · 1:3 · "),
        "A4 landscape at 1:3"
    );
    let portrait = unroll_vase(
        "sheet-a4-portrait",
        &[
            "--paper",
            "a4",
            "--sheet",
            "portrait",
            "--date",
            "2026-01-01",
        ],
    );
    let svg = svg_of(&portrait);
    assert_eq!(attr(&svg, "width"), "210mm");
    assert_eq!(attr(&svg, "height"), "297mm");
    // The beaker (r 35, 110 mm tall; rollout ≈ 220 × 110 mm) fits A3 landscape at 1:1 but
    // not A4; asking for 1:3 at most gives 1:3.
    let samples = temp_dir("sheet-beaker-sample");
    let out = potroll(&["sample", "beaker", "-o", samples.to_str().unwrap()]);
    assert!(out.status.success());
    let beaker = samples.join("beaker.obj");
    let a3 = unroll_model(
        "sheet-a3",
        &beaker,
        &["--paper", "A3", "--date", "2026-01-01"],
    );
    let svg = std::fs::read_to_string(a3.join("beaker.potroll.svg")).unwrap();
    assert_eq!(attr(&svg, "width"), "420mm");
    assert!(svg.contains("<title>beaker.obj · 1:1 · "));
    let a4_beaker = unroll_model(
        "sheet-a4-beaker",
        &beaker,
        &["--paper", "A4", "--date", "2026-01-01"],
    );
    let svg = std::fs::read_to_string(a4_beaker.join("beaker.potroll.svg")).unwrap();
    assert!(svg.contains("<title>beaker.obj · 1:2 · "));
    let a3_3 = unroll_vase(
        "sheet-a3-3",
        &["--paper", "A3", "--scale", "1:3", "--date", "2026-01-01"],
    );
    assert!(svg_of(&a3_3).contains("<title>vase.obj · 1:3 · "));
    // The report says which scale was used.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a4.join("vase.potroll.json")).unwrap())
            .unwrap();
    assert_eq!(json["scale"], "1:3");
}

#[test]
fn bad_sheet_options_are_usage_errors() {
    let model = root().join("samples/vase.obj");
    let dir = temp_dir("sheet-bad");
    for args in [
        ["--paper", "A5"],
        ["--sheet", "square"],
        ["--date", "2026-02-30"],
        ["--date", "yesterday"],
    ] {
        let mut all = vec![
            "unroll",
            model.to_str().unwrap(),
            "-o",
            dir.to_str().unwrap(),
        ];
        all.extend_from_slice(&args);
        let out = potroll(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(args[0]), "{args:?}: {err}");
    }
    assert!(names(&dir).is_empty());
}

#[test]
fn the_pdf_is_the_sheet_in_points() {
    let dir = unroll_vase(
        "sheet-pdf",
        &["--pdf", "--paper", "A4", "--date", "2026-01-01"],
    );
    assert!(names(&dir).contains(&"vase.potroll.pdf".to_string()));
    let pdf = std::fs::read(dir.join("vase.potroll.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF-"));
    let text = String::from_utf8_lossy(&pdf);
    let mb = text.find("/MediaBox [0 0 ").expect("media box");
    let w = number_after(&text[mb..], "/MediaBox [0 0 ");
    let rest = &text[mb + "/MediaBox [0 0 ".len()..];
    let h = number_after(rest, " ");
    // A4 landscape: 297 × 210 mm = 841.89 × 595.28 pt.
    assert!(
        (w - 841.89).abs() < 0.05 && (h - 595.28).abs() < 0.05,
        "{w} × {h}"
    );
    // Without --pdf there is none.
    let plain = unroll_vase("sheet-no-pdf", &["--date", "2026-01-01"]);
    assert!(!names(&plain).contains(&"vase.potroll.pdf".to_string()));

    // poppler renders it (when installed): a page of the right size in pixels, not blank.
    if !tool_present("pdftoppm") {
        potroll::util::test_support::skip("pdftoppm (Debian poppler-utils) is not installed");
        return;
    }
    let out = Command::new("pdftoppm")
        .args(["-r", "50", "-png", "-singlefile"])
        .arg(dir.join("vase.potroll.pdf"))
        .arg(dir.join("poppler"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(dir.join("poppler.png")).unwrap().to_rgb8();
    // 297 × 210 mm at 50 dpi = 584.6 × 413.4 px (poppler rounds up).
    assert!(
        img.width().abs_diff(585) <= 1 && img.height().abs_diff(413) <= 1,
        "{} × {}",
        img.width(),
        img.height()
    );
    let inked = img
        .pixels()
        .filter(|p| p.0.iter().any(|&c| c < 200))
        .count();
    assert!(inked > 5000, "{inked} inked pixels");
}

/// Is `tool` on the PATH?
fn tool_present(tool: &str) -> bool {
    Command::new(tool).arg("--version").output().is_ok()
        || Command::new(tool).arg("-v").output().is_ok()
}

/// Mean absolute difference per channel (0..255) of two RGBA images of one size, composited
/// on white.
fn mean_abs_diff(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let on_white = |p: &image::Rgba<u8>, c: usize| {
        let a = f64::from(p.0[3]) / 255.0;
        f64::from(p.0[c]) * a + 255.0 * (1.0 - a)
    };
    let mut sum = 0.0;
    for (p, q) in a.pixels().zip(b.pixels()) {
        for c in 0..3 {
            sum += (on_white(p, c) - on_white(q, c)).abs();
        }
    }
    sum / (3.0 * f64::from(a.width()) * f64::from(a.height()))
}

/// Largest mean absolute difference per channel accepted between Inkscape's and resvg's
/// 96 dpi renders of the sheet. Measured 0.365 on the vase sheet with Inkscape 1.2.2
/// (anti-aliasing of the strokes and image resampling differ); set with margin.
const INKSCAPE_TOLERANCE: f64 = 1.5;

#[test]
fn inkscape_opens_the_layers_and_exports_like_resvg() {
    if !tool_present("inkscape") {
        potroll::util::test_support::skip("inkscape is not installed (apt-get install inkscape)");
        return;
    }
    let dir = unroll_vase("sheet-inkscape", &["--date", "2026-01-01"]);
    let svg_path = dir.join("vase.potroll.svg");
    let run = |args: &[&str]| {
        let out = Command::new("inkscape")
            .args(args)
            .arg(&svg_path)
            .env("HOME", &dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "inkscape {args:?}: {err}");
        (String::from_utf8_lossy(&out.stdout).into_owned(), err)
    };
    let (listing, _) = run(&["--query-all"]);
    let ids: Vec<&str> = listing
        .lines()
        .filter_map(|l| l.split(',').next())
        .collect();
    for layer in [
        "decoration",
        "linework",
        "outlines",
        "labels",
        "profile",
        "scale-bar",
        "title-block",
    ] {
        assert!(ids.contains(&layer), "--query-all lacks {layer}: {ids:?}");
    }
    let png = dir.join("inkscape.png");
    let pdf = dir.join("inkscape.pdf");
    for (kind, path) in [("png", &png), ("pdf", &pdf)] {
        let (_, err) = run(&[
            &format!("--export-type={kind}"),
            &format!("--export-filename={}", path.display()),
            "--export-dpi=96",
        ]);
        assert!(path.exists(), "no {kind} from inkscape: {err}");
        // GLib's "** (inkscape:…): WARNING" lines about the GTK recent-files manager come
        // from running headless; errors and criticals do not.
        for line in err.lines() {
            assert!(
                !(line.contains("ERROR") || line.contains("CRITICAL")),
                "inkscape reported a problem exporting {kind}: {err}"
            );
        }
    }
    assert!(std::fs::read(&pdf).unwrap().starts_with(b"%PDF-"));

    // Inkscape's render against resvg's, both at 96 dpi.
    let ink = image::open(&png).unwrap().to_rgba8();
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let tree = resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default()).unwrap();
    let size = tree.size().to_int_size();
    assert!(
        (i64::from(ink.width()) - i64::from(size.width())).abs() <= 1
            && (i64::from(ink.height()) - i64::from(size.height())).abs() <= 1,
        "inkscape {}×{} vs resvg {}×{}",
        ink.width(),
        ink.height(),
        size.width(),
        size.height()
    );
    let mut pixmap = tiny_skia::Pixmap::new(ink.width(), ink.height()).unwrap();
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    let ours =
        image::RgbaImage::from_raw(ink.width(), ink.height(), pixmap.data().to_vec()).unwrap();
    // tiny-skia's pixels are premultiplied: unpremultiply for the comparison.
    let ours = image::RgbaImage::from_fn(ours.width(), ours.height(), |x, y| {
        let p = ours.get_pixel(x, y).0;
        let a = u32::from(p[3]);
        let un = |c: u8| {
            (u32::from(c) * 255 + a / 2)
                .checked_div(a)
                .map_or(0, |v| v.min(255) as u8)
        };
        image::Rgba([un(p[0]), un(p[1]), un(p[2]), p[3]])
    });
    let d = mean_abs_diff(&ink, &ours);
    println!("inkscape vs resvg at 96 dpi: mean |Δ| per channel {d:.3}");
    assert!(
        d <= INKSCAPE_TOLERANCE,
        "mean |Δ| {d:.3} > {INKSCAPE_TOLERANCE}"
    );
}

/// The start tag of the element with `id` in `svg`.
fn tag_of<'a>(svg: &'a str, id: &str) -> &'a str {
    let at = svg
        .find(&format!(" id=\"{id}\""))
        .unwrap_or_else(|| panic!("{id} missing"));
    let start = svg[..at].rfind('<').expect("tag start");
    &svg[start..at + svg[at..].find('>').expect("tag end")]
}

/// The numeric attribute `name` of `tag`.
fn num_attr(tag: &str, name: &str) -> f64 {
    let key = format!(" {name}=\"");
    let v = tag.find(&key).unwrap_or_else(|| panic!("{name} missing")) + key.len();
    tag[v..v + tag[v..].find('"').expect("quote")]
        .parse()
        .expect("number")
}

#[test]
fn the_line_art_lies_on_its_fragment_where_the_sheet_puts_it() {
    // The sheet moves the rollout right of the profile: the line art must move with it.
    let dir = unroll_vase("sheet-linework-placed", &["--date", "2026-03-31"]);
    let svg = svg_of(&dir);
    for k in 0..3 {
        let image = tag_of(&svg, &format!("decoration-{k}"));
        let (x, y) = (num_attr(image, "x"), num_attr(image, "y"));
        let (w, h) = (num_attr(image, "width"), num_attr(image, "height"));
        let d = attr(tag_of(&svg, &format!("linework-{k}")), "d");
        let nums: Vec<f64> = d
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
            .filter(|t| !t.is_empty())
            .map(|t| t.parse().expect("number"))
            .collect();
        assert!(nums.len() > 20, "fragment {k} has line art");
        // Two pixels of the bake past the image are allowed (ink carried past the outline).
        let slack = 1.0;
        for p in nums.chunks_exact(2) {
            assert!(
                p[0] >= x - slack
                    && p[0] <= x + w + slack
                    && p[1] >= y - slack
                    && p[1] <= y + h + slack,
                "fragment {k}: line-art point {p:?} outside its image {x},{y} {w}×{h}"
            );
        }
    }
}
