//! The files: an animated GIF with one frame per clip frame on the clip's clock, a filmstrip PNG of N
//! panels, a directory of PNGs; and a failed render leaves an earlier good file untouched.

mod render_support;

use duet::humanoid::Humanoid;
use duet::render::{render_clip, CameraKind, Frame, Output, RenderOptions};
use nalgebra::Vector3;
use render_support::*;

/// Ten frames of the pair walking towards each other.
fn clip(h: &Humanoid) -> Vec<Frame> {
    let z = h.rest_positions()[0].z;
    (0..10)
        .map(|t| {
            let s = 0.02 * t as f64;
            let a = pose(h, "a", Vector3::new(-0.7 + s, 0.0, z), 0.0, HANDSHAKE);
            let b = pose(
                h,
                "b",
                Vector3::new(0.7 - s, 0.0, z),
                std::f64::consts::PI,
                HANDSHAKE,
            );
            let mut f = frame(vec![a, b], vec![], "walk_in");
            f.caption.time = t as f64 / 30.0;
            f
        })
        .collect()
}

fn small() -> RenderOptions {
    RenderOptions {
        width: 200,
        height: 150,
        supersample: 1,
    }
}

fn decode_png(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn gif_has_every_frame_on_the_clip_clock() {
    let h = Humanoid::default_description();
    let frames = clip(&h);
    let path = out_dir().join("walk_in.gif");
    let report = render_clip(
        &h,
        &frames,
        30.0,
        CameraKind::Follow,
        small(),
        &Output::Gif(path.clone()),
        0,
    )
    .unwrap();
    assert_eq!(report.frames_rendered, 10);
    assert!((report.clip_s - 10.0 / 30.0).abs() < 1e-12);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&path).unwrap()).unwrap();
    let (mut n, mut delay_cs) = (0, 0u32);
    let mut first: Option<Vec<u8>> = None;
    let mut changed = false;
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (200, 150));
        n += 1;
        delay_cs += f.delay as u32;
        match &first {
            None => first = Some(f.buffer.to_vec()),
            Some(b) => changed |= *b != f.buffer.to_vec(),
        }
    }
    assert_eq!(n, 10);
    assert_eq!(delay_cs, 33, "10 frames at 30 fps last 0.33 s");
    assert!(changed, "the characters move between frames");
    assert!(!path.with_file_name(".walk_in.gif.partial").exists());
}

#[test]
fn filmstrip_and_frame_directory() {
    let h = Humanoid::default_description();
    let frames = clip(&h);
    let path = out_dir().join("walk_in_strip.png");
    let out = Output::from_path(&path, Some(4)).unwrap();
    let report = render_clip(&h, &frames, 30.0, CameraKind::Side, small(), &out, 0).unwrap();
    assert_eq!(report.frames_rendered, 4);
    let (w, hgt, rgb) = decode_png(&path);
    assert_eq!((w, hgt), (4 * 200 + 3 * 4, 150));
    // The white gaps between panels.
    for y in 0..150 {
        let i = 3 * (y * w as usize + 200);
        assert_eq!(&rgb[i..i + 3], &[255, 255, 255]);
    }

    let dir = out_dir().join("walk_in_frames");
    let _ = std::fs::remove_dir_all(&dir);
    let out =
        Output::from_path(std::path::Path::new(&format!("{}/", dir.display())), None).unwrap();
    let report = render_clip(&h, &frames, 30.0, CameraKind::Front, small(), &out, 0).unwrap();
    assert_eq!(report.files.len(), 10);
    for (i, f) in report.files.iter().enumerate() {
        assert_eq!(
            f.file_name().unwrap().to_string_lossy(),
            format!("frame_{i:05}.png")
        );
        assert_eq!(decode_png(f).0, 200);
    }
}

#[test]
fn a_failed_render_keeps_the_earlier_file() {
    let h = Humanoid::default_description();
    let mut frames = clip(&h);
    let path = out_dir().join("keep.gif");
    render_clip(
        &h,
        &frames,
        30.0,
        CameraKind::Side,
        small(),
        &Output::Gif(path.clone()),
        0,
    )
    .unwrap();
    let before = std::fs::read(&path).unwrap();
    frames[6].characters[1].pos[16].x = f64::NAN;
    let err = render_clip(
        &h,
        &frames,
        30.0,
        CameraKind::Side,
        small(),
        &Output::Gif(path.clone()),
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("character `b` body L_Elbow has a non-finite pose"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&path).unwrap(),
        before,
        "the earlier GIF is untouched"
    );
    assert!(
        !path.with_file_name(".keep.gif.partial").exists(),
        "no partial file left behind"
    );
}
