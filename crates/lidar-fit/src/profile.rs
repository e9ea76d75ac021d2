//! The scan file of one lidar scan (`wakesteer lidar-fit`, docs/lidar-fit.md): a CSV whose
//! header names its form.
//!
//! - `y_m,u_mps`: a reconstructed along-wind profile (lateral position, speed), fitted with
//!   [`crate::Fitter::fit_profile`];
//! - `x_m,y_m,z_m,vlos_mps`: focus points in the lidar frame (lidar at the origin) and their
//!   line-of-sight speeds, fitted with [`crate::Fitter::fit_los`].
//!
//! An empty speed is a dropout (NaN); positions must be numbers. Extra columns are ignored;
//! blanks around a field are trimmed.

use std::path::Path;

use nalgebra::Point3;

/// A scan read from its file.
#[derive(Debug, Clone, PartialEq)]
pub enum ScanFile {
    /// `y_m,u_mps`.
    Profile {
        /// Lateral positions, m.
        y_m: Vec<f64>,
        /// Speeds, m/s (NaN = dropout).
        u_mps: Vec<f64>,
    },
    /// `x_m,y_m,z_m,vlos_mps`.
    Los {
        /// Focus points, lidar frame, m.
        points_m: Vec<Point3<f64>>,
        /// LOS speeds, m/s (NaN = dropout).
        vlos_mps: Vec<f64>,
    },
}

/// Why a scan file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScanFileError {
    /// The file could not be read.
    #[error("cannot read `{path}`: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The CSV itself is malformed (a row of another length, bad quoting, not UTF-8).
    #[error("CSV: {message}")]
    Csv {
        /// The CSV reader's message.
        message: String,
    },
    /// The header names neither form.
    #[error("the CSV header must name `y_m,u_mps` or `x_m,y_m,z_m,vlos_mps`, found `{header}`")]
    Header {
        /// The header found.
        header: String,
    },
    /// A field that is not a number (or an empty position).
    #[error("data row {row}, column `{column}`: `{text}` is not a number")]
    NotANumber {
        /// 1-based data row.
        row: usize,
        /// The column's name.
        column: String,
        /// The field (at most 32 characters of it).
        text: String,
    },
}

fn csv_error(e: csv::Error) -> ScanFileError {
    ScanFileError::Csv {
        message: e.to_string(),
    }
}

impl ScanFile {
    /// Reads a scan file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ScanFileError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScanFileError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse_csv(&text)
    }

    /// Parses a scan file's text; never panics.
    pub fn parse_csv(text: &str) -> Result<Self, ScanFileError> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let headers = reader.headers().map_err(csv_error)?.clone();
        let column = |name: &str| headers.iter().position(|h| h == name);
        let los = ["x_m", "y_m", "z_m", "vlos_mps"].map(column);
        let profile = ["y_m", "u_mps"].map(column);
        let wanted: Vec<usize> = if los.iter().all(Option::is_some) {
            los.iter().flatten().copied().collect()
        } else if profile.iter().all(Option::is_some) {
            profile.iter().flatten().copied().collect()
        } else {
            return Err(ScanFileError::Header {
                header: headers.iter().collect::<Vec<_>>().join(","),
            });
        };
        let speed_column = wanted.len() - 1;
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for (line, record) in reader.records().enumerate() {
            let record = record.map_err(csv_error)?;
            let row = wanted
                .iter()
                .enumerate()
                .map(|(k, &c)| {
                    let field = record.get(c).unwrap_or("");
                    // An empty speed is a dropout; positions must be numbers.
                    if k == speed_column && field.is_empty() {
                        return Ok(f64::NAN);
                    }
                    field.parse::<f64>().map_err(|_| ScanFileError::NotANumber {
                        row: line + 1,
                        column: headers[c].to_string(),
                        text: field.chars().take(32).collect(),
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(row);
        }
        Ok(if wanted.len() == 4 {
            ScanFile::Los {
                points_m: rows.iter().map(|r| Point3::new(r[0], r[1], r[2])).collect(),
                vlos_mps: rows.iter().map(|r| r[3]).collect(),
            }
        } else {
            ScanFile::Profile {
                y_m: rows.iter().map(|r| r[0]).collect(),
                u_mps: rows.iter().map(|r| r[1]).collect(),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms_read_and_an_empty_speed_is_a_dropout() {
        let p = ScanFile::parse_csv("y_m, u_mps,extra\n-10,7.5,x\n0,,y\n").unwrap();
        let ScanFile::Profile { y_m, u_mps } = p else {
            panic!("{p:?}")
        };
        assert_eq!(y_m, [-10.0, 0.0]);
        assert!(u_mps[0] == 7.5 && u_mps[1].is_nan());
        let l = ScanFile::parse_csv("vlos_mps,x_m,y_m,z_m\n7,535,1,0\n").unwrap();
        assert_eq!(
            l,
            ScanFile::Los {
                points_m: vec![Point3::new(535.0, 1.0, 0.0)],
                vlos_mps: vec![7.0],
            }
        );
    }

    #[test]
    fn bad_files_are_named_errors() {
        let e = ScanFile::parse_csv("a,b\n1,2\n").unwrap_err();
        assert_eq!(
            e,
            ScanFileError::Header {
                header: "a,b".into()
            }
        );
        let e = ScanFile::parse_csv("y_m,u_mps\n1,x\n").unwrap_err();
        assert_eq!(
            e,
            ScanFileError::NotANumber {
                row: 1,
                column: "u_mps".into(),
                text: "x".into()
            }
        );
        // An empty position is not a dropout.
        assert!(ScanFile::parse_csv("y_m,u_mps\n,7\n").is_err());
        assert!(matches!(
            ScanFile::parse_csv("y_m,u_mps\n1,2,3\n"),
            Err(ScanFileError::Csv { .. })
        ));
        let e = ScanFile::from_path("/nonexistent/scan.csv").unwrap_err();
        assert!(e.to_string().contains("/nonexistent/scan.csv"), "{e}");
        assert_eq!(
            ScanFile::parse_csv("y_m,u_mps\n").unwrap(),
            ScanFile::Profile {
                y_m: vec![],
                u_mps: vec![]
            }
        );
    }
}
