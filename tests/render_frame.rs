//! One frame: it is not blank, the caption is drawn, and each character's pixels fall where the camera
//! projects its bodies.

mod render_support;

use duet::humanoid::{Humanoid, Shape, NUM_BODIES};
use duet::render::{
    output, BodyPoses, Camera, CameraKind, CameraRig, Frame, RenderOptions, Renderer,
};
use nalgebra::{Point3, Vector3};
use render_support::*;

/// World centre of every shape of a character, with its radius (half the smallest box side for boxes).
fn shape_centres(h: &Humanoid, c: &BodyPoses) -> Vec<(Point3<f64>, f64)> {
    let mut out = Vec::new();
    for b in 0..NUM_BODIES {
        for s in &h.bodies[b].shapes {
            let (local, r) = match s {
                Shape::Capsule { from, to, radius } => (
                    Vector3::from(*from) * 0.5 + Vector3::from(*to) * 0.5,
                    *radius,
                ),
                Shape::Sphere { center, radius } => (Vector3::from(*center), *radius),
                Shape::Box {
                    center,
                    half_extents,
                } => (
                    Vector3::from(*center),
                    half_extents.iter().cloned().fold(f64::INFINITY, f64::min),
                ),
            };
            out.push((c.pos[b] + c.rot[b] * local, r));
        }
    }
    out
}

fn rig(kind: CameraKind, frame: &Frame, opts: &RenderOptions) -> Camera {
    CameraRig::fit(
        kind,
        std::slice::from_ref(frame),
        opts.width,
        opts.height,
        opts.caption_height(frame.caption.lines().len()),
    )
    .unwrap()
    .camera(0)
}

#[test]
fn rendered_frame_is_not_blank_and_has_a_readable_caption() {
    let h = Humanoid::default_description();
    let (a, b) = handshake_pair(&h);
    let (ga, gb) = facing_pair(&h);
    let frame = frame(vec![a, b], vec![ga, gb], "handshake_test");
    let opts = RenderOptions::default();
    let cam = rig(CameraKind::Side, &frame, &opts);
    let mut r = Renderer::new(&h, opts).unwrap();
    let img = r.render(&frame, &cam).unwrap().clone();
    output::write_png(&out_dir().join("frame_side.png"), &img).unwrap();

    let band = opts.caption_height(3);
    let (na, nb) = (count(&img, band, is_a), count(&img, band, is_b));
    assert!(na > 2000 && nb > 2000, "character pixels: a {na}, b {nb}");
    let mut colours: Vec<[u8; 3]> = img
        .rgb
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    colours.sort();
    colours.dedup();
    assert!(
        colours.len() > 500,
        "shading gives many colours, got {}",
        colours.len()
    );
    // Caption text: near-white pixels inside the dark band, in each of its three lines.
    let lh = band / 3;
    for line in 0..3 {
        let mut white = 0;
        for y in line * lh..(line + 1) * lh {
            for x in 0..img.width {
                white += (img.pixel(x, y).iter().all(|v| *v > 230)) as usize;
            }
        }
        assert!(white > 150, "caption line {line} has {white} text pixels");
    }
    // Shading: the characters are not flat colour.
    let blues: Vec<u8> = (band..img.height)
        .flat_map(|y| (0..img.width).map(move |x| (x, y)))
        .map(|(x, y)| img.pixel(x, y))
        .filter(|p| is_a(*p))
        .map(|p| p[2])
        .collect();
    let (lo, hi) = (blues.iter().min().unwrap(), blues.iter().max().unwrap());
    assert!(hi - lo > 80, "a's blue channel spans {lo}..{hi}");
}

#[test]
fn character_pixels_fall_where_the_camera_projects_their_bodies() {
    let h = Humanoid::default_description();
    let (a, b) = handshake_pair(&h);
    let frame = frame(vec![a.clone(), b.clone()], vec![], "projection_test");
    let opts = RenderOptions::default();
    let mut r = Renderer::new(&h, opts).unwrap();
    for kind in CameraKind::ALL {
        let cam = rig(kind, &frame, &opts);
        let img = r.render(&frame, &cam).unwrap().clone();
        output::write_png(
            &out_dir().join(format!("projection_{}.png", kind.name())),
            &img,
        )
        .unwrap();
        let band = opts.caption_height(3) as f64;
        for (who, c, mine) in [("a", &a, is_a as fn([u8; 3]) -> bool), ("b", &b, is_b)] {
            let centres = shape_centres(&h, c);
            let mut hits = 0;
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for (p, radius) in &centres {
                let [x, y, z] = cam.project(p).expect("in front of the camera");
                assert!(
                    x >= 0.0 && y >= band && x < opts.width as f64 && y < opts.height as f64,
                    "{who} body at {x},{y} outside the picture ({})",
                    kind.name()
                );
                let px = img.pixel(x as usize, y as usize);
                // From the side the two never overlap, so every body shows; from front and follow the
                // nearer character may hide parts of the other, but the pixel is one of the two.
                if mine(px) {
                    hits += 1;
                } else {
                    assert!(
                        kind != CameraKind::Side && (is_a(px) || is_b(px)),
                        "{who} body centre at ({x:.0}, {y:.0}) is {px:?} ({})",
                        kind.name()
                    );
                }
                let rpx = radius * cam.focal / z + 2.0;
                lo = [lo[0].min(x - rpx), lo[1].min(y - rpx)];
                hi = [hi[0].max(x + rpx), hi[1].max(y + rpx)];
            }
            assert!(
                hits * 2 > centres.len(),
                "{who}: only {hits} of {} body centres show ({})",
                centres.len(),
                kind.name()
            );
            // And the converse: no pixel of the character lies outside its projected bodies.
            if kind == CameraKind::Side {
                for y in band as usize..img.height {
                    for x in 0..img.width {
                        if mine(img.pixel(x, y)) {
                            let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
                            assert!(fx >= lo[0] - 6.0 && fx <= hi[0] + 6.0 && fy >= lo[1] - 6.0 && fy <= hi[1] + 6.0, "{who} pixel ({x}, {y}) outside its projected bodies {lo:?}..{hi:?}");
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn contacts_are_drawn_where_they_project() {
    let h = Humanoid::default_description();
    let (a, b) = handshake_pair(&h);
    let mut frame = frame(vec![a.clone(), b], vec![], "contact_test");
    let point = a.pos[23];
    frame.contacts.push(duet::render::Contact {
        point,
        force: Vector3::new(0.0, 0.0, 150.0),
    });
    let opts = RenderOptions::default();
    let cam = rig(CameraKind::Side, &frame, &opts);
    let mut r = Renderer::new(&h, opts).unwrap();
    let img = r.render(&frame, &cam).unwrap().clone();
    output::write_png(&out_dir().join("contact_side.png"), &img).unwrap();
    let [x, y, _] = cam.project(&point).unwrap();
    assert_eq!(
        img.pixel(x as usize, y as usize),
        duet::render::renderer::CONTACT
    );
    // The arrow points up (150 N -> 0.3 m): red pixels above the point.
    let [_, ty, _] = cam.project(&(point + Vector3::new(0.0, 0.0, 0.2))).unwrap();
    assert_eq!(
        img.pixel(x as usize, ty as usize),
        duet::render::renderer::CONTACT
    );
}
