//! World conventions and the BNO055 helpers against geometric truth.

use crate::common::{angle_deg, unit_quat, unit_vec3};
use mimu_calib::Fault;
use mimu_calib::formulas::opengl_from_bno055;
use mimu_calib::world::WorldError;
use mimu_calib::world::{
    Bno055Placement, World, bno055_quat_from_bytes, bno055_quat_from_registers, change_of_world,
    convert_orientation, convert_vector, remapped_from_chip,
};
use mimu_calib::{Mat3, Quat, Vec3};
use proptest::prelude::*;

fn world() -> impl Strategy<Value = World> {
    proptest::sample::select(World::ALL.to_vec())
}

#[test]
fn every_world_labels_east_north_up_as_documented() {
    let (e, n, u) = (Vec3::X, Vec3::Y, Vec3::Z); // ENU
    let cases = [
        (World::Enu, Vec3::X, Vec3::Y, Vec3::Z, true),
        (World::Bno055, Vec3::X, Vec3::Y, Vec3::Z, true),
        (World::Blender, Vec3::X, Vec3::Y, Vec3::Z, true),
        (World::Nwu, -Vec3::Y, Vec3::X, Vec3::Z, true),
        (World::Ned, Vec3::Y, Vec3::X, -Vec3::Z, true),
        (World::OpenGl, Vec3::X, -Vec3::Z, Vec3::Y, true),
        (World::SteamVr, Vec3::X, -Vec3::Z, Vec3::Y, true),
        (World::Unity, Vec3::X, Vec3::Z, Vec3::Y, false),
        (World::Unreal, Vec3::Y, Vec3::X, Vec3::Z, false),
    ];
    for (w, east, north, up, right) in cases {
        let m = w.from_enu();
        assert_eq!((m * e, m * n, m * u), (east, north, up), "{w:?}");
        assert_eq!(w.is_right_handed(), right, "{w:?}");
        assert_eq!(w.up(), up);
    }
}

/// (4.1) is the BNO055-to-OpenGL case of the general change of world.
#[test]
fn change_of_world_from_bno055_to_opengl_is_formula_4_1() {
    let m = change_of_world(World::Bno055, World::OpenGl);
    let paper = Mat3::from_cols(Vec3::X, -Vec3::Z, Vec3::Y); // rows [1,0,0],[0,0,1],[0,-1,0]
    assert_eq!(m, paper);
    assert!(angle_deg(Quat::from_mat3(&m), opengl_from_bno055()) < 1e-5);
    let q = Quat::from_rotation_x(0.4) * Quat::from_rotation_z(1.2);
    let converted = convert_orientation(q, World::Bno055, World::OpenGl).expect("unit");
    assert!(angle_deg(converted, mimu_calib::formulas::bno055_to_opengl(q)) < 1e-5);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// change_of_world(a, c) = change_of_world(b, c) * change_of_world(a, b),
    /// orthogonal, and a -> b -> a is the identity for vectors.
    #[test]
    fn changes_of_world_compose_and_invert(a in world(), b in world(), c in world(), v in unit_vec3()) {
        let (ab, bc, ac) = (change_of_world(a, b), change_of_world(b, c), change_of_world(a, c));
        prop_assert!((bc * ab).abs_diff_eq(ac, 1e-6));
        prop_assert!((ab.transpose() * ab).abs_diff_eq(Mat3::IDENTITY, 1e-6));
        prop_assert!(convert_vector(convert_vector(v, a, b), b, a).abs_diff_eq(v, 1e-6));
        prop_assert_eq!(ab.determinant() > 0.0, a.is_right_handed() == b.is_right_handed());
    }

    /// The converted orientation turns the converted vector as the original
    /// turned the original: R' v = M (R v) within one handedness (the
    /// sensor frame kept), R' (M v) = M (R v) across a mirror (the sensor
    /// frame mirrored too); the result is always a unit rotation.
    #[test]
    fn converted_orientation_rotates_converted_vectors_the_same_way(
        a in world(), b in world(), q in unit_quat(), v in unit_vec3(),
    ) {
        let r = convert_orientation(q, a, b).expect("unit");
        prop_assert!((r.length() - 1.0).abs() < 1e-5 && r.w >= 0.0);
        let target = convert_vector(q * v, a, b);
        let got = if a.is_right_handed() == b.is_right_handed() {
            r * v
        } else {
            r * convert_vector(v, a, b)
        };
        prop_assert!(got.abs_diff_eq(target, 1e-5), "{:?} -> {:?}: {} vs {}", a, b, got, target);
        // and back again
        let back = convert_orientation(r, b, a).expect("unit");
        prop_assert!(angle_deg(back, q) < 1e-3);
    }

    /// A sensor turned about up in one world keeps its up-pointing axis
    /// on the up of every other world: `a.up()` in the kept sensor frame,
    /// or the mirrored `b.up()` across a mirror, goes to `b.up()`.
    #[test]
    fn a_turn_about_up_keeps_the_sensors_up_axis_on_up(a in world(), b in world(), angle in -3.0f32..3.0) {
        let turn = Quat::from_axis_angle(a.up(), angle);
        let r = convert_orientation(turn, a, b).expect("unit");
        let sensor_up = if a.is_right_handed() == b.is_right_handed() { a.up() } else { b.up() };
        prop_assert!((r * sensor_up).abs_diff_eq(b.up(), 1e-5));
    }
}

#[test]
fn bno055_registers_decode_at_2_to_the_minus_14() {
    // A quarter turn about z: w = x... = cos 45 = 11585.2 / 16384
    let q = bno055_quat_from_registers([11585, 0, 0, 11585]).expect("near unit");
    assert!(angle_deg(q, Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)) < 0.01);
    assert!((q.length() - 1.0).abs() < 1e-6); // normalised
    let bytes = [0x41, 0x2d, 0, 0, 0, 0, 0x41, 0x2d]; // 0x2d41 = 11585, LSB first
    assert_eq!(bno055_quat_from_bytes(bytes), Ok(q));
    // negative values: -16384 is the identity too
    assert_eq!(
        bno055_quat_from_registers([-16384, 0, 0, 0]),
        Ok(Quat::IDENTITY)
    );
    assert_eq!(
        bno055_quat_from_bytes([0x00, 0xc0, 0, 0, 0, 0, 0, 0]),
        Ok(Quat::IDENTITY)
    );
    // all zero before fusion has started, and raw values read as if unscaled
    assert!(matches!(
        bno055_quat_from_registers([0; 4]),
        Err(WorldError::Fault(Fault::NotUnit { .. }))
    ));
    assert!(matches!(
        bno055_quat_from_registers([i16::MAX; 4]),
        Err(WorldError::Fault(Fault::NotUnit { .. }))
    ));
}

proptest! {
    /// Every 16-bit register pattern decodes to a unit rotation or is refused.
    #[test]
    fn any_bno055_register_pattern_decodes_to_a_unit_rotation_or_an_error(raw in any::<[i16; 4]>()) {
        if let Ok(q) = bno055_quat_from_registers(raw) {
            prop_assert!((q.length() - 1.0).abs() < 1e-5);
        }
    }
}

/// Of the 64 x 16 register pairs (6-bit config, 4-bit sign), exactly the 24
/// rotations of the axes are accepted (6 permutations x 4 sign patterns of
/// determinant +1), each the signed permutation its bits name.
#[test]
fn axis_remap_registers_accept_exactly_the_24_rotations() {
    let mut valid = 0;
    for config in 0..64u8 {
        for sign in 0..16u8 {
            match remapped_from_chip(config, sign) {
                Ok(q) => {
                    valid += 1;
                    let m = Mat3::from_quat(q);
                    for (k, bit) in [(0usize, 2u8), (1, 1), (2, 0)] {
                        let source = (config >> (2 * k)) & 3;
                        let negate = sign & (1 << bit) != 0;
                        let chip_axis = [Vec3::X, Vec3::Y, Vec3::Z][usize::from(source)];
                        let reported = m * chip_axis;
                        let expected =
                            [Vec3::X, Vec3::Y, Vec3::Z][k] * if negate { -1.0 } else { 1.0 };
                        assert!(
                            reported.abs_diff_eq(expected, 1e-6),
                            "{config:#x} {sign:#x}"
                        );
                    }
                }
                Err(e) => assert_eq!(
                    e,
                    WorldError::InvalidAxisRemap {
                        axis_map_config: config,
                        axis_map_sign: sign
                    }
                ),
            }
        }
    }
    assert_eq!(valid, 24);
}

#[test]
fn the_datasheet_placements_are_rotations_and_p1_is_the_identity() {
    for p in Bno055Placement::ALL {
        let (config, sign) = p.registers();
        assert_eq!(
            remapped_from_chip(config, sign),
            Ok(p.remapped_from_chip()),
            "{p:?}"
        );
    }
    assert_eq!(Bno055Placement::P1.remapped_from_chip(), Quat::IDENTITY);
    // P0..P7 are eight distinct mountings
    for (i, a) in Bno055Placement::ALL.iter().enumerate() {
        for b in &Bno055Placement::ALL[i + 1..] {
            assert!(
                angle_deg(a.remapped_from_chip(), b.remapped_from_chip()) > 1.0,
                "{a:?} {b:?}"
            );
        }
    }
}

/// The remap composes as documented: with the chip at `glob_from_chip`,
/// the BNO055 reports `glob_from_remapped = glob_from_chip * chip_from_remapped`.
#[test]
fn remapped_output_recovers_the_chip_orientation() {
    let glob_from_chip = Quat::from_rotation_y(0.3) * Quat::from_rotation_z(-1.1);
    for p in Bno055Placement::ALL {
        let remapped_from_chip = p.remapped_from_chip();
        let reported = glob_from_chip * remapped_from_chip.inverse();
        // a vector fixed on the chip lands in the same world direction
        let v_chip = Vec3::new(0.2, -0.7, 0.4);
        let v_remapped = remapped_from_chip * v_chip;
        assert!(
            (reported * v_remapped).abs_diff_eq(glob_from_chip * v_chip, 1e-6),
            "{p:?}"
        );
    }
}

/// Issue 17, part 4: worlds and axes by name live in the library. Every
/// name parses back to its world or axis, in any case, and an unknown one
/// is refused naming those there are.
#[test]
fn every_world_and_axis_name_parses_back_and_unknown_names_are_refused() {
    use mimu_calib::world::{Axis, World};
    for w in World::ALL {
        assert_eq!(w.name().parse::<World>().expect("parses"), w);
        assert_eq!(w.name().to_uppercase().parse::<World>().expect("parses"), w);
    }
    for a in Axis::ALL {
        assert_eq!(a.name().parse::<Axis>().expect("parses"), a);
        assert!(a.unit().is_normalized());
    }
    let e = "zup".parse::<World>().expect_err("an up, not a world");
    assert!(e.to_string().contains("enu, nwu, ned"), "{e}");
    assert!("+w".parse::<Axis>().is_err() && "up".parse::<Axis>().is_err());
}
