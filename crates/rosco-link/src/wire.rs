//! ROSCO's wind-farm-control wire format (ROSCO 2.10: `zmq_client.c`, `ZeroMQInterface.f90`,
//! `rosco_registry/wfc_interface.yaml`).
//!
//! A request is one string of 17 comma-separated `%.6e` values, sent as the whole 357-byte
//! buffer (17 × 21) with NUL padding after the text. A reply is 8 comma-separated values; the
//! client receives it into a 357-byte buffer that it does not terminate and splits it with
//! `strtok` into an 8-element array without a bound, so a reply here is always exactly 8 finite
//! values followed by a NUL, at most [`CLIENT_BUFFER_BYTES`] bytes in all.
//!
//! Parsing never panics on any bytes: every failure is a [`WireError`].

use std::fmt::Write as _;

/// The client's receive (and send) buffer: 17 values × (20 characters + 1).
pub const CLIENT_BUFFER_BYTES: usize = 17 * 21;

/// The names of the 17 request values, in wire order (`wfc_interface.yaml`'s `measurements`).
pub const REQUEST_FIELDS: [&str; 17] = [
    "ZMQ_ID",
    "iStatus",
    "Time",
    "VS_MechGenPwr",
    "VS_GenPwr",
    "GenSpeed",
    "RotSpeed",
    "GenTqMeas",
    "NacHeading",
    "NacVane",
    "HorWindV",
    "rootMOOP(1)",
    "rootMOOP(2)",
    "rootMOOP(3)",
    "FA_Acc_TT",
    "NacIMU_FA_RAcc",
    "Azimuth",
];

/// The names of the 8 reply values, in wire order (`wfc_interface.yaml`'s `setpoints`).
pub const REPLY_FIELDS: [&str; 8] = [
    "ZMQ_TorqueOffset",
    "ZMQ_YawOffset",
    "ZMQ_PitOffset(1)",
    "ZMQ_PitOffset(2)",
    "ZMQ_PitOffset(3)",
    "ZMQ_R_Speed",
    "ZMQ_R_Torque",
    "ZMQ_R_Pitch",
];

/// One turbine's request, in ROSCO's units (`LocalVar` after `ReadAvrSWAP`: angles in degrees,
/// speeds in rad/s, powers in W, torque in N·m, time in s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Request {
    /// `ZMQ_ID` from DISCON.IN (an integer sent as a float).
    pub zmq_id: f64,
    /// `iStatus`: 0 first call, 1 running, −1 last call.
    pub i_status: f64,
    /// Simulation time (s).
    pub time_s: f64,
    /// `VS_MechGenPwr` (W).
    pub mech_gen_power_w: f64,
    /// `VS_GenPwr`, the electrical power (W).
    pub gen_power_w: f64,
    /// `GenSpeed` (rad/s).
    pub gen_speed_rad_s: f64,
    /// `RotSpeed` (rad/s).
    pub rot_speed_rad_s: f64,
    /// `GenTqMeas` (N·m).
    pub gen_torque_nm: f64,
    /// `NacHeading`, the nacelle heading (deg; `avrSWAP(37)` × 180/π).
    pub nac_heading_deg: f64,
    /// `NacVane`, the wind direction relative to the nacelle (deg; `avrSWAP(24)` × 180/π).
    pub nac_vane_deg: f64,
    /// `HorWindV`, the hub-height horizontal wind speed (m/s).
    pub hor_wind_mps: f64,
    /// `rootMOOP(1..3)`, blade-root out-of-plane moments (N·m).
    pub root_moop_nm: [f64; 3],
    /// `FA_Acc_TT`, tower-top fore-aft acceleration (m/s²).
    pub fa_acc_tt_m_s2: f64,
    /// `NacIMU_FA_RAcc`, nacelle IMU fore-aft rotational acceleration (rad/s²).
    pub nac_imu_fa_racc_rad_s2: f64,
    /// `Azimuth` (rad).
    pub azimuth_rad: f64,
}

/// Why a message could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WireError {
    /// The text before the first NUL is not ASCII/UTF-8.
    #[error("message is not text (byte {offset} of {len} is not UTF-8)")]
    NotText {
        /// Where decoding stopped.
        offset: usize,
        /// Bytes before the first NUL.
        len: usize,
    },
    /// Wrong number of comma-separated values.
    #[error("message has {found} comma-separated values, expected {expected}")]
    FieldCount {
        /// Values found.
        found: usize,
        /// Values expected.
        expected: usize,
    },
    /// A value is not a number.
    #[error("value {index} ({name}) `{text}` is not a number")]
    NotANumber {
        /// 0-based position.
        index: usize,
        /// The field's name.
        name: &'static str,
        /// The text (at most 32 characters of it).
        text: String,
    },
}

/// The text of a message: the bytes up to the first NUL (the client pads with NULs).
fn message_text(bytes: &[u8]) -> Result<&str, WireError> {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    std::str::from_utf8(&bytes[..end]).map_err(|e| WireError::NotText {
        offset: e.valid_up_to(),
        len: end,
    })
}

/// Parses `N` comma-separated numbers (blanks around each ignored, as the client's
/// `delete_blank_spaces_in_string` intends); `names` names each for errors.
pub(crate) fn parse_values<const N: usize>(
    bytes: &[u8],
    names: &[&'static str; N],
) -> Result<[f64; N], WireError> {
    let text = message_text(bytes)?;
    let mut values = [0.0; N];
    let mut found = 0;
    for (index, field) in text.split(',').enumerate() {
        found += 1;
        if index >= N {
            continue;
        }
        let field = field.trim_matches(|c: char| c.is_ascii_whitespace());
        values[index] = field.parse::<f64>().map_err(|_| WireError::NotANumber {
            index,
            name: names[index],
            text: field.chars().take(32).collect(),
        })?;
    }
    if found != N {
        return Err(WireError::FieldCount { found, expected: N });
    }
    Ok(values)
}

impl Request {
    /// Parses one request (NUL padding allowed). NaN and ±∞ are read as such — whether they
    /// are acceptable is the caller's decision ([`crate::link`]).
    pub fn parse(bytes: &[u8]) -> Result<Self, WireError> {
        let v = parse_values(bytes, &REQUEST_FIELDS)?;
        Ok(Self::from_values(v))
    }

    /// From the 17 values in wire order.
    pub fn from_values(v: [f64; 17]) -> Self {
        Self {
            zmq_id: v[0],
            i_status: v[1],
            time_s: v[2],
            mech_gen_power_w: v[3],
            gen_power_w: v[4],
            gen_speed_rad_s: v[5],
            rot_speed_rad_s: v[6],
            gen_torque_nm: v[7],
            nac_heading_deg: v[8],
            nac_vane_deg: v[9],
            hor_wind_mps: v[10],
            root_moop_nm: [v[11], v[12], v[13]],
            fa_acc_tt_m_s2: v[14],
            nac_imu_fa_racc_rad_s2: v[15],
            azimuth_rad: v[16],
        }
    }

    /// The 17 values in wire order.
    pub fn values(&self) -> [f64; 17] {
        [
            self.zmq_id,
            self.i_status,
            self.time_s,
            self.mech_gen_power_w,
            self.gen_power_w,
            self.gen_speed_rad_s,
            self.rot_speed_rad_s,
            self.gen_torque_nm,
            self.nac_heading_deg,
            self.nac_vane_deg,
            self.hor_wind_mps,
            self.root_moop_nm[0],
            self.root_moop_nm[1],
            self.root_moop_nm[2],
            self.fa_acc_tt_m_s2,
            self.nac_imu_fa_racc_rad_s2,
            self.azimuth_rad,
        ]
    }

    /// The request as ROSCO's client writes it (`%.6e` values, then NUL padding to the
    /// client's 357-byte buffer): for clients and tests that stand in for ROSCO.
    pub fn to_client_bytes(&self) -> Vec<u8> {
        let mut text = String::with_capacity(CLIENT_BUFFER_BYTES);
        for (i, v) in self.values().iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            push_c_exp(&mut text, *v);
        }
        let mut bytes = text.into_bytes();
        bytes.resize(CLIENT_BUFFER_BYTES.max(bytes.len() + 1), 0);
        bytes
    }
}

/// Appends `v` as C's `%.6e` writes it (`-2.500000e+01`, `nan`, `inf`), which C's `atof` reads.
fn push_c_exp(out: &mut String, v: f64) {
    if !v.is_finite() {
        let _ = write!(
            out,
            "{}",
            if v.is_nan() {
                "nan".into()
            } else {
                v.to_string()
            }
        );
        return;
    }
    let s = format!("{v:.6e}");
    // Rust writes `2.5e1`-style exponents; C writes a sign and at least two digits.
    let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let _ = write!(
        out,
        "{mantissa}e{}{:02}",
        if exponent < 0 { '-' } else { '+' },
        exponent.abs()
    );
}

/// The 8 set-points of a reply, in ROSCO's units (yaw offset in degrees as ROSCO applies it:
/// `NacHeadingTarget = WindDir + ZMQ_YawOffset`, docs/conventions.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reply {
    /// The 8 values in wire order ([`REPLY_FIELDS`]).
    pub values: [f64; 8],
}

impl Default for Reply {
    /// ROSCO's defaults (`setpoints_default`): no offsets, power-reference ratios 1.
    fn default() -> Self {
        Self {
            values: [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
        }
    }
}

/// A reply ready to send: at most [`CLIENT_BUFFER_BYTES`] bytes, NUL-terminated.
#[derive(Debug, Clone, Copy)]
pub struct ReplyBytes {
    buf: [u8; CLIENT_BUFFER_BYTES],
    len: usize,
}

impl ReplyBytes {
    /// The bytes to send, the terminating NUL included.
    pub fn as_bytes(&self) -> &[u8] {
        &self.buf[..self.len]
    }
}

impl Reply {
    /// The defaults with the yaw offset `yaw_offset_deg`.
    pub fn with_yaw_offset(yaw_offset_deg: f64) -> Self {
        let mut r = Self::default();
        r.values[1] = yaw_offset_deg;
        r
    }

    /// The yaw offset (deg).
    pub fn yaw_offset_deg(&self) -> f64 {
        self.values[1]
    }

    /// The wire form. A non-finite value (never produced here, but the type allows it) is sent
    /// as its default, so the client never reads `nan` into a set-point.
    pub fn to_bytes(&self) -> ReplyBytes {
        let defaults = Reply::default().values;
        let mut text = String::with_capacity(8 * 16);
        for (i, (&v, &d)) in self.values.iter().zip(&defaults).enumerate() {
            if i > 0 {
                text.push(',');
            }
            push_c_exp(&mut text, if v.is_finite() { v } else { d });
        }
        // 8 finite `%.6e` values are at most 8 × 14 + 7 = 119 bytes: always fits.
        let mut buf = [0u8; CLIENT_BUFFER_BYTES];
        let len = text.len().min(CLIENT_BUFFER_BYTES - 1);
        buf[..len].copy_from_slice(&text.as_bytes()[..len]);
        ReplyBytes { buf, len: len + 1 }
    }

    /// Parses a reply as the client reads it (for tests and clients standing in for ROSCO).
    pub fn parse(bytes: &[u8]) -> Result<Self, WireError> {
        Ok(Self {
            values: parse_values(bytes, &REPLY_FIELDS)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_like_c() {
        let mut s = String::new();
        push_c_exp(&mut s, -25.0);
        assert_eq!(s, "-2.500000e+01");
        s.clear();
        push_c_exp(&mut s, 1.5e-7);
        assert_eq!(s, "1.500000e-07");
        s.clear();
        push_c_exp(&mut s, 0.0);
        assert_eq!(s, "0.000000e+00");
        s.clear();
        push_c_exp(&mut s, 3.0e200);
        assert_eq!(s, "3.000000e+200");
    }

    #[test]
    fn default_reply_is_roscos() {
        let r = Reply::default().to_bytes();
        assert_eq!(
            r.as_bytes(),
            b"0.000000e+00,0.000000e+00,0.000000e+00,0.000000e+00,0.000000e+00,1.000000e+00,1.000000e+00,1.000000e+00\0"
        );
    }

    #[test]
    fn parses_a_client_request() {
        let mut v = [0.0; 17];
        v[0] = 2.0;
        v[2] = 12.5;
        v[8] = -90.0;
        v[9] = 3.25;
        let bytes = Request::from_values(v).to_client_bytes();
        assert_eq!(bytes.len(), CLIENT_BUFFER_BYTES);
        let r = Request::parse(&bytes).unwrap();
        assert_eq!(r.values(), v);
    }

    #[test]
    fn refuses_wrong_counts_and_text() {
        assert!(matches!(
            Request::parse(b"1,2,3\0\0"),
            Err(WireError::FieldCount {
                found: 3,
                expected: 17
            })
        ));
        assert!(matches!(
            Request::parse(b""),
            Err(WireError::NotANumber { index: 0, .. })
        ));
        let mut bad = Request::from_values([1.0; 17]).to_client_bytes();
        bad[3] = b'x';
        assert!(matches!(
            Request::parse(&bad),
            Err(WireError::NotANumber { index: 0, .. })
        ));
        assert!(matches!(
            Request::parse(&[0xff, 0xfe]),
            Err(WireError::NotText { .. })
        ));
    }
}
