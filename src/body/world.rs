//! World conventions and their conversions, generalising (4.1); the
//! BNO055's raw quaternion registers and axis-remap placements.
//!
//! Frames follow the crate's [conventions](crate#conventions). Every world
//! is described by how it labels the three physical directions east, north
//! and up:
//!
//! ```text
//! world          x       y       z       handed   up
//! Enu, Bno055    east    north   up      right    +z
//! Nwu (x-io)     north   west    up      right    +z
//! Ned            north   east    down    right    -z
//! OpenGl,        east    up      south   right    +y   (z toward the viewer,
//! SteamVr                                               who faces north)
//! Blender        east    north   up      right    +z   (-y is Blender's "front")
//! Unity          east    up      north   left     +y
//! Unreal         north   east    up      left     +z
//! ```
//!
//! A change between two right-handed (or two left-handed) worlds is a
//! rotation: orientations are carried across as in (4.1),
//! `to_from_sensor = to_from_from * from_from_sensor`, and the sensor's own
//! frame is kept. A change of handedness is a mirror `M` (determinant -1),
//! and no rotation takes a right-handed sensor frame to a left-handed one:
//! the sensor frame is mirrored with the world, by the same relabelling, and
//! the orientation becomes `M * R * M^-1`, again a rotation. Either way the
//! converted orientation turns the converted vector as the original turned
//! the original: see [`convert_orientation`].

use glam::{Mat3, Quat, Vec3};

use crate::math::rotation::Fault;
use crate::math::rotation::{canonical, check_quat};

/// A world (global) frame convention.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum World {
    /// East, north, up (right-handed, z up).
    Enu,
    /// North, west, up: x-io's x-IMU3 and IMU-Mocap (right-handed, z up).
    Nwu,
    /// North, east, down: aerospace (right-handed, z down).
    Ned,
    /// The BNO055's fusion output: east, north, up, as [`World::Enu`].
    Bno055,
    /// OpenGL: x east, y up, z south, toward a viewer facing north
    /// (right-handed, y up).
    OpenGl,
    /// SteamVR / OpenVR: as [`World::OpenGl`].
    SteamVr,
    /// Blender: x east, y north, z up (right-handed, z up), as ENU.
    Blender,
    /// Unity: x east, y up, z north (left-handed, y up).
    Unity,
    /// Unreal Engine: x north (forward), y east (right), z up
    /// (left-handed, z up).
    Unreal,
}

impl World {
    /// The world's name, as [`FromStr`](core::str::FromStr) takes it:
    /// `enu`, `nwu`, `ned`, `bno055`, `opengl`, `steamvr`, `blender`,
    /// `unity`, `unreal`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::world::World;
    ///
    /// assert_eq!(World::Nwu.name(), "nwu");
    /// assert_eq!("NWU".parse::<World>()?, World::Nwu); // any case
    /// assert!("zup".parse::<World>().is_err()); // an up, not a world
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Enu => "enu",
            Self::Nwu => "nwu",
            Self::Ned => "ned",
            Self::Bno055 => "bno055",
            Self::OpenGl => "opengl",
            Self::SteamVr => "steamvr",
            Self::Blender => "blender",
            Self::Unity => "unity",
            Self::Unreal => "unreal",
        }
    }

    /// Every world, for iteration.
    pub const ALL: [Self; 9] = [
        Self::Enu,
        Self::Nwu,
        Self::Ned,
        Self::Bno055,
        Self::OpenGl,
        Self::SteamVr,
        Self::Blender,
        Self::Unity,
        Self::Unreal,
    ];

    /// The matrix `world_from_enu`: a vector's coordinates in this world
    /// from its east, north, up coordinates. Orthogonal, determinant +1 for
    /// a right-handed world and -1 for a left-handed one.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Vec3, world::World};
    ///
    /// // North is -z in OpenGL (toward the screen, away from the viewer).
    /// let north_enu = Vec3::Y;
    /// assert_eq!(World::OpenGl.from_enu() * north_enu, -Vec3::Z);
    /// assert_eq!(World::Unity.from_enu().determinant(), -1.0);
    /// ```
    #[must_use]
    pub const fn from_enu(self) -> Mat3 {
        // Columns: where east, north and up land in this world.
        let (e, n, u) = match self {
            Self::Enu | Self::Bno055 | Self::Blender => (Vec3::X, Vec3::Y, Vec3::Z),
            Self::Nwu => (Vec3::NEG_Y, Vec3::X, Vec3::Z),
            Self::Ned => (Vec3::Y, Vec3::X, Vec3::NEG_Z),
            Self::OpenGl | Self::SteamVr => (Vec3::X, Vec3::NEG_Z, Vec3::Y),
            Self::Unity => (Vec3::X, Vec3::Z, Vec3::Y),
            Self::Unreal => (Vec3::Y, Vec3::X, Vec3::Z),
        };
        Mat3::from_cols(e, n, u)
    }

    /// The world's up, in its own coordinates: the `up_glob` to calibrate
    /// with.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Vec3, world::World};
    ///
    /// assert_eq!(World::Bno055.up(), Vec3::Z);
    /// assert_eq!(World::Ned.up(), -Vec3::Z);
    /// ```
    #[must_use]
    pub fn up(self) -> Vec3 {
        self.from_enu() * Vec3::Z
    }

    /// Whether the world is right-handed.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::world::World;
    ///
    /// assert!(World::OpenGl.is_right_handed() && !World::Unreal.is_right_handed());
    /// ```
    #[must_use]
    pub fn is_right_handed(self) -> bool {
        self.from_enu().determinant() > 0.0
    }
}

/// The matrix `to_from_from` between two worlds: orthogonal, determinant -1
/// across a change of handedness.
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, world::{World, change_of_world}};
///
/// // (4.1): BNO055 up goes to OpenGL's +y, north to -z.
/// let m = change_of_world(World::Bno055, World::OpenGl);
/// assert_eq!(m * Vec3::Z, Vec3::Y);
/// assert_eq!(m * Vec3::Y, -Vec3::Z);
/// ```
#[must_use]
pub fn change_of_world(from: World, to: World) -> Mat3 {
    // from_enu is orthogonal: its inverse is its transpose.
    to.from_enu() * from.from_enu().transpose()
}

/// A vector's coordinates in world `from`, carried to world `to`.
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, world::{World, convert_vector}};
///
/// // Unreal's forward (+x) is north; in Unity north is +z.
/// assert_eq!(convert_vector(Vec3::X, World::Unreal, World::Unity), Vec3::Z);
/// ```
#[must_use]
pub fn convert_vector(v: Vec3, from: World, to: World) -> Vec3 {
    change_of_world(from, to) * v
}

/// An orientation `from_from_sensor` carried to world `to`, generalising
/// (4.1).
///
/// ```text
/// same handedness:   to_from_sensor  = M * from_from_sensor          (sensor frame kept)
/// handedness change: to_from_sensor' = M * from_from_sensor * M^-1   (sensor frame mirrored too)
/// ```
///
/// where `M` is [`change_of_world`]`(from, to)`. In the first case the
/// result turns any sensor-frame vector `v` to `M * (R * v)`; in the second
/// it turns the mirrored `M * v` to `M * (R * v)`. `M * R * M^-1` is a
/// rotation even where `M` is a mirror: with `P = -M`, a rotation, it equals
/// `P * R * P^-1`.
///
/// Going from a right-handed world to another right-handed one by way of
/// a left-handed one relabels the sensor frame (twice mirrored, by
/// different relabellings), so it differs from the direct conversion by a
/// fixed rotation on the right; a round trip `a -> b -> a` is exact.
///
/// # Errors
///
/// [`WorldError::Fault`] for a bad quaternion.
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Vec3, world::{World, convert_orientation, convert_vector}};
///
/// let q = Quat::from_rotation_z(0.5); // a sensor turned 0.5 rad about up (ENU)
/// let v = Vec3::new(0.3, -0.2, 0.9);
/// // into OpenGL (a rotation): the sensor frame is kept
/// let gl = convert_orientation(q, World::Enu, World::OpenGl)?;
/// assert!((gl * v).abs_diff_eq(convert_vector(q * v, World::Enu, World::OpenGl), 1e-6));
/// // into Unity (a mirror): the sensor frame is mirrored with the world
/// let unity = convert_orientation(q, World::Enu, World::Unity)?;
/// let mirrored_v = convert_vector(v, World::Enu, World::Unity);
/// assert!((unity * mirrored_v).abs_diff_eq(convert_vector(q * v, World::Enu, World::Unity), 1e-6));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn convert_orientation(
    from_from_sensor: Quat,
    from: World,
    to: World,
) -> Result<Quat, WorldError> {
    let q = check_quat(from_from_sensor)?;
    let m = change_of_world(from, to);
    Ok(if m.determinant() > 0.0 {
        canonical(Quat::from_mat3(&m) * q)
    } else {
        carry(m, q)
    })
}

/// A rotation `r` carried through the mirror `m` (an orthogonal matrix of
/// determinant -1): `M * R * M^-1`, computed as `P * R * P^-1` with the
/// rotation `P = -M`; canonical. The frame it turns is mirrored with the
/// world, as [`convert_orientation`] has it for worlds of other
/// handedness.
pub(crate) fn carry(m: Mat3, r: Quat) -> Quat {
    carry_by(mirror_turn(m), r)
}

/// The rotation `P = -M` of a mirror `m`, for [`carry_by`].
pub(crate) fn mirror_turn(m: Mat3) -> Quat {
    Quat::from_mat3(&-m)
}

/// [`carry`] with the mirror's rotation `p` ([`mirror_turn`]) found once:
/// `P * R * P^-1`, canonical.
pub(crate) fn carry_by(p: Quat, r: Quat) -> Quat {
    canonical(p * r * p.conjugate())
}

/// The BNO055's quaternion from its raw registers `QUA_DATA_W`..`QUA_DATA_Z`
/// (0x20 to 0x27): signed 16-bit, 1 LSB = 2^-14, in the register order
/// `[w, x, y, z]`. The result is `glob_from_sensor` in [`World::Bno055`]
/// for the (remapped) sensor frame, checked and normalised: the 2^-14 steps
/// leave the norm up to about 2e-4 off 1.
///
/// # Errors
///
/// [`WorldError::Fault`] ([`Fault::NotUnit`]) for registers that do not hold a unit quaternion
/// (all zero before the fusion has started, for instance).
///
/// # Example
///
/// ```
/// use mimu_calib::world::bno055_quat_from_registers;
///
/// let q = bno055_quat_from_registers([16384, 0, 0, 0])?; // identity
/// assert_eq!(q, mimu_calib::Quat::IDENTITY);
/// assert!(bno055_quat_from_registers([0, 0, 0, 0]).is_err());
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn bno055_quat_from_registers(raw: [i16; 4]) -> Result<Quat, WorldError> {
    const SCALE: f32 = 1.0 / 16384.0;
    let [w, x, y, z] = raw.map(|r| f32::from(r) * SCALE);
    Ok(check_quat(Quat::from_xyzw(x, y, z, w))?)
}

/// [`bno055_quat_from_registers`] from the 8 bytes read from register 0x20
/// on (each value least significant byte first).
///
/// # Errors
///
/// As [`bno055_quat_from_registers`].
///
/// # Example
///
/// ```
/// use mimu_calib::world::bno055_quat_from_bytes;
///
/// let q = bno055_quat_from_bytes([0x00, 0x40, 0, 0, 0, 0, 0, 0])?; // w = 0x4000
/// assert_eq!(q, mimu_calib::Quat::IDENTITY);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn bno055_quat_from_bytes(bytes: [u8; 8]) -> Result<Quat, WorldError> {
    let r = |i: usize| i16::from_le_bytes([bytes[2 * i], bytes[2 * i + 1]]);
    bno055_quat_from_registers([r(0), r(1), r(2), r(3)])
}

/// A BNO055 reading straight from its registers to `glob_from_sensor` in
/// the world `world`: [`bno055_quat_from_registers`], then
/// [`convert_orientation`] from [`World::Bno055`].
///
/// # Errors
///
/// As [`bno055_quat_from_registers`].
///
/// # Example
///
/// ```
/// use mimu_calib::{Vec3, world::{World, bno055_glob_from_sensor}};
///
/// // A chip lying flat, its x axis to the east: identity in the BNO055 world.
/// let gl = bno055_glob_from_sensor([16384, 0, 0, 0], World::OpenGl)?;
/// assert!((gl * Vec3::Z).abs_diff_eq(Vec3::Y, 1e-6)); // the chip's z is OpenGL's up
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn bno055_glob_from_sensor(raw: [i16; 4], world: World) -> Result<Quat, WorldError> {
    convert_orientation(bno055_quat_from_registers(raw)?, World::Bno055, world)
}

/// The BNO055's axis-remap placements P0 to P7 (datasheet, section 3.4),
/// as written to `AXIS_MAP_CONFIG` (0x41) and `AXIS_MAP_SIGN` (0x42). P1 is
/// the power-on default. Each is a rotation from the chip's own axes to
/// the axes it then reports in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Bno055Placement {
    /// `AXIS_MAP_CONFIG` 0x21, `AXIS_MAP_SIGN` 0x04.
    P0,
    /// `AXIS_MAP_CONFIG` 0x24, `AXIS_MAP_SIGN` 0x00 (the default).
    P1,
    /// `AXIS_MAP_CONFIG` 0x24, `AXIS_MAP_SIGN` 0x06.
    P2,
    /// `AXIS_MAP_CONFIG` 0x21, `AXIS_MAP_SIGN` 0x02.
    P3,
    /// `AXIS_MAP_CONFIG` 0x24, `AXIS_MAP_SIGN` 0x03.
    P4,
    /// `AXIS_MAP_CONFIG` 0x21, `AXIS_MAP_SIGN` 0x01.
    P5,
    /// `AXIS_MAP_CONFIG` 0x21, `AXIS_MAP_SIGN` 0x07.
    P6,
    /// `AXIS_MAP_CONFIG` 0x24, `AXIS_MAP_SIGN` 0x05.
    P7,
}

impl Bno055Placement {
    /// All eight placements.
    pub const ALL: [Self; 8] = [
        Self::P0,
        Self::P1,
        Self::P2,
        Self::P3,
        Self::P4,
        Self::P5,
        Self::P6,
        Self::P7,
    ];

    /// The register values `(AXIS_MAP_CONFIG, AXIS_MAP_SIGN)`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::world::Bno055Placement;
    ///
    /// assert_eq!(Bno055Placement::P1.registers(), (0x24, 0x00));
    /// ```
    #[must_use]
    pub const fn registers(self) -> (u8, u8) {
        match self {
            Self::P0 => (0x21, 0x04),
            Self::P1 => (0x24, 0x00),
            Self::P2 => (0x24, 0x06),
            Self::P3 => (0x21, 0x02),
            Self::P4 => (0x24, 0x03),
            Self::P5 => (0x21, 0x01),
            Self::P6 => (0x21, 0x07),
            Self::P7 => (0x24, 0x05),
        }
    }

    /// The rotation `remapped_from_chip` that the placement's registers
    /// describe: see [`remapped_from_chip`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Vec3, world::Bno055Placement};
    ///
    /// // P0: reported x = -chip y, reported y = chip x, z kept: a quarter turn about z.
    /// let q = Bno055Placement::P0.remapped_from_chip();
    /// assert!((q * Vec3::Y).abs_diff_eq(-Vec3::X, 1e-6));
    /// ```
    #[must_use]
    pub fn remapped_from_chip(self) -> Quat {
        let (config, sign) = self.registers();
        // The datasheet's eight values are all valid rotations.
        remapped_from_chip(config, sign).unwrap_or(Quat::IDENTITY)
    }
}

/// The rotation `remapped_from_chip` described by the BNO055 registers
/// `AXIS_MAP_CONFIG` and `AXIS_MAP_SIGN`: the reported frame's coordinates
/// of a vector from its coordinates in the chip's own axes.
///
/// `AXIS_MAP_CONFIG` bits 1:0, 3:2 and 5:4 name the chip axis (0 = x, 1 = y,
/// 2 = z) reported as x, y and z; `AXIS_MAP_SIGN` bits 2, 1 and 0 negate
/// the reported x, y and z. The BNO055 then reports the orientation of the
/// remapped frame: `glob_from_chip = glob_from_remapped * remapped_from_chip`.
///
/// # Errors
///
/// [`WorldError::InvalidAxisRemap`] if the configuration repeats an axis or uses
/// the value 3, or if the signs make a mirror (the chip's fusion needs a
/// right-handed frame).
///
/// # Example
///
/// ```
/// use mimu_calib::world::{WorldError, remapped_from_chip};
///
/// assert!(remapped_from_chip(0x24, 0x00).is_ok()); // the default
/// assert!(matches!(remapped_from_chip(0x24, 0x01), Err(WorldError::InvalidAxisRemap { .. }))); // a mirror
/// assert!(matches!(remapped_from_chip(0x20, 0x00), Err(WorldError::InvalidAxisRemap { .. }))); // x twice
/// ```
pub fn remapped_from_chip(axis_map_config: u8, axis_map_sign: u8) -> Result<Quat, WorldError> {
    let invalid = WorldError::InvalidAxisRemap {
        axis_map_config,
        axis_map_sign,
    };
    let source = |k: u8| (axis_map_config >> (2 * k)) & 0b11;
    let (sx, sy, sz) = (source(0), source(1), source(2));
    if axis_map_config >> 6 != 0
        || sx == 3
        || sy == 3
        || sz == 3
        || sx == sy
        || sy == sz
        || sx == sz
    {
        return Err(invalid);
    }
    let axis = |s: u8| match s {
        0 => Vec3::X,
        1 => Vec3::Y,
        _ => Vec3::Z,
    };
    let signed = |bit: u8, v: Vec3| {
        if axis_map_sign & (1 << bit) != 0 {
            -v
        } else {
            v
        }
    };
    // Rows: reported x, y, z in chip coordinates.
    let rows = [
        signed(2, axis(sx)),
        signed(1, axis(sy)),
        signed(0, axis(sz)),
    ];
    let m = Mat3::from_cols(rows[0], rows[1], rows[2]).transpose();
    if axis_map_sign >> 3 != 0 || m.determinant() < 0.0 {
        return Err(invalid);
    }
    Ok(canonical(Quat::from_mat3(&m)))
}

impl core::str::FromStr for World {
    type Err = WorldError;

    /// A world by its [`name`](World::name), in any case.
    ///
    /// # Errors
    ///
    /// [`WorldError::UnknownName`] naming the worlds there are.
    fn from_str(text: &str) -> Result<Self, WorldError> {
        let t = text.trim();
        Self::ALL
            .into_iter()
            .find(|w| w.name().eq_ignore_ascii_case(t))
            .ok_or_else(|| WorldError::UnknownName {
                name: t.into(),
                known: alloc::format!("worlds are {}", Self::ALL.map(Self::name).join(", ")),
            })
    }
}

/// A signed axis of a sensor's or a segment's frame, such as the axis of
/// the reference sensor that points forward
/// ([`Method::Static`](crate::Method::Static)'s `forward_in_reference`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Axis {
    /// `+x`.
    PosX,
    /// `-x`.
    NegX,
    /// `+y`.
    PosY,
    /// `-y`.
    NegY,
    /// `+z`.
    PosZ,
    /// `-z`.
    NegZ,
}

impl Axis {
    /// Every axis, for iteration.
    pub const ALL: [Self; 6] = [
        Self::PosX,
        Self::NegX,
        Self::PosY,
        Self::NegY,
        Self::PosZ,
        Self::NegZ,
    ];

    /// Its unit vector.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Vec3, world::Axis};
    ///
    /// let forward: Axis = "-z".parse()?;
    /// assert_eq!(forward.unit(), Vec3::NEG_Z);
    /// assert_eq!("+X".parse::<Axis>()?.unit(), Vec3::X);
    /// assert_eq!(Axis::NegY.name(), "-y");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn unit(self) -> Vec3 {
        match self {
            Self::PosX => Vec3::X,
            Self::NegX => Vec3::NEG_X,
            Self::PosY => Vec3::Y,
            Self::NegY => Vec3::NEG_Y,
            Self::PosZ => Vec3::Z,
            Self::NegZ => Vec3::NEG_Z,
        }
    }

    /// Its name, as [`FromStr`](core::str::FromStr) takes it: `+x`, `-x`,
    /// `+y`, `-y`, `+z`, `-z` (`x`, `y`, `z` are taken as positive).
    ///
    /// # Example
    ///
    /// See [`Axis::unit`].
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::PosX => "+x",
            Self::NegX => "-x",
            Self::PosY => "+y",
            Self::NegY => "-y",
            Self::PosZ => "+z",
            Self::NegZ => "-z",
        }
    }
}

impl core::str::FromStr for Axis {
    type Err = WorldError;

    /// An axis by its [`name`](Axis::name), in any case.
    ///
    /// # Errors
    ///
    /// [`WorldError::UnknownName`] naming the axes there are.
    fn from_str(text: &str) -> Result<Self, WorldError> {
        let t = text.trim();
        let t = if t.len() == 1 {
            alloc::format!("+{t}")
        } else {
            t.into()
        };
        Self::ALL
            .into_iter()
            .find(|a| a.name().eq_ignore_ascii_case(&t))
            .ok_or_else(|| WorldError::UnknownName {
                name: text.trim().into(),
                known: alloc::format!("axes are {}", Self::ALL.map(Self::name).join(", ")),
            })
    }
}

// A calibration in a named world: here, beside the worlds, so that the
// calibration (above the body in the pipeline) does not import them.
impl crate::calib::Calibrator {
    /// A new session in a named world (its up is [`World::up`]):
    /// say where the sensors' orientations are given, not which axis is up.
    ///
    /// # Errors
    ///
    /// [`WorldError::LeftHandedWorld`] for a left-handed world (Unity, Unreal):
    /// the crate's rotations are right-handed, so convert the sensors'
    /// orientations first, with
    /// [`world::convert_orientation`](convert_orientation).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, world::World};
    ///
    /// let cal = Calibrator::in_world(World::Nwu, CalibrationOptions::default())?; // x-io: north-west-up
    /// # let _ = cal;
    /// assert!(Calibrator::in_world(World::Unity, CalibrationOptions::default()).is_err());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn in_world(
        world: World,
        options: crate::calib::CalibrationOptions,
    ) -> Result<Self, WorldError> {
        if !world.is_right_handed() {
            return Err(WorldError::LeftHandedWorld { world });
        }
        Ok(Self::new(world.up(), options))
    }
}

/// What can go wrong with worlds and the BNO055's registers: a name that
/// is no world or axis, a left-handed world where a right-handed one is
/// needed, registers that hold no rotation.
///
/// `?` turns it into the crate's [`Error`](crate::Error)
/// ([`Error::World`](crate::Error::World)), with the same text.
///
/// # Example
///
/// ```
/// use mimu_calib::world::{World, WorldError};
///
/// let e = "upside-down".parse::<World>().unwrap_err();
/// assert!(matches!(e, WorldError::UnknownName { .. }));
/// assert!(e.to_string().starts_with("\"upside-down\" is not known: the worlds are enu, "));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum WorldError {
    /// A quaternion is unusable (NaN, infinite or not unit).
    Fault(Fault),
    /// BNO055 axis-remap registers that do not describe a rotation.
    InvalidAxisRemap {
        /// The `AXIS_MAP_CONFIG` value.
        axis_map_config: u8,
        /// The `AXIS_MAP_SIGN` value.
        axis_map_sign: u8,
    },
    /// A left-handed world where a right-handed one is needed.
    LeftHandedWorld {
        /// The world.
        world: World,
    },
    /// A name (of a world, an axis) that is not one of those known.
    UnknownName {
        /// The name given.
        name: alloc::string::String,
        /// What is known instead, as a phrase: `worlds are enu, nwu, ...`.
        known: alloc::string::String,
    },
}

impl From<Fault> for WorldError {
    fn from(fault: Fault) -> Self {
        Self::Fault(fault)
    }
}

impl core::fmt::Display for WorldError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Fault(fault) => fault.fmt_alone(f),
            Self::InvalidAxisRemap {
                axis_map_config,
                axis_map_sign,
            } => write!(
                f,
                "the BNO055 axis remap 0x{axis_map_config:02x} / sign 0x{axis_map_sign:02x} is not a \
                 rotation of the chip's axes"
            ),
            Self::LeftHandedWorld { world } => write!(
                f,
                "the {world:?} world is left-handed: convert the orientations to a right-handed \
                 world first (world::convert_orientation)"
            ),
            Self::UnknownName { name, known } => {
                write!(f, "{name:?} is not known: the {known}")
            }
        }
    }
}

impl core::error::Error for WorldError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Fault(fault) => Some(fault),
            _ => None,
        }
    }
}
