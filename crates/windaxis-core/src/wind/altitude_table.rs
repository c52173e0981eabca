//! A horizontal wind tabulated against altitude (north and east components), linear between
//! breakpoints and held constant beyond the ends.

use nalgebra::Vector2;

/// Why a table cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AltitudeTableError {
    #[error("the table needs at least 2 altitudes, got {0}")]
    TooShort(usize),
    #[error("{altitudes} altitudes but {north} north and {east} east values")]
    Lengths {
        altitudes: usize,
        north: usize,
        east: usize,
    },
    #[error(
        "altitudes must increase strictly: altitude[{index}] = {value} m is not above the one before"
    )]
    NotIncreasing { index: usize, value: f64 },
    #[error("value {index} of the table is not finite")]
    NotFinite { index: usize },
}

/// Wind (north, east) against altitude.
#[derive(Debug, Clone, PartialEq)]
pub struct AltitudeTable {
    altitude_m: Vec<f64>,
    horizontal_mps: Vec<Vector2<f64>>,
}

impl AltitudeTable {
    pub fn new(
        altitude_m: Vec<f64>,
        north_mps: &[f64],
        east_mps: &[f64],
    ) -> Result<Self, AltitudeTableError> {
        let n = altitude_m.len();
        if north_mps.len() != n || east_mps.len() != n {
            return Err(AltitudeTableError::Lengths {
                altitudes: n,
                north: north_mps.len(),
                east: east_mps.len(),
            });
        }
        if n < 2 {
            return Err(AltitudeTableError::TooShort(n));
        }
        for (index, v) in altitude_m
            .iter()
            .chain(north_mps)
            .chain(east_mps)
            .enumerate()
        {
            if !v.is_finite() {
                return Err(AltitudeTableError::NotFinite { index: index % n });
            }
        }
        if let Some(index) = (1..n).find(|&i| altitude_m[i] <= altitude_m[i - 1]) {
            return Err(AltitudeTableError::NotIncreasing {
                index,
                value: altitude_m[index],
            });
        }
        Ok(Self {
            altitude_m,
            horizontal_mps: north_mps
                .iter()
                .zip(east_mps)
                .map(|(n, e)| Vector2::new(*n, *e))
                .collect(),
        })
    }

    pub fn altitudes_m(&self) -> &[f64] {
        &self.altitude_m
    }

    /// (north, east) wind at `altitude_m` and its derivative with respect to altitude, 1/s.
    /// Within a segment [h_i, h_{i+1}) the slope is that segment's; outside the table the wind
    /// is held and the slope is zero.
    #[inline]
    pub fn at(&self, altitude_m: f64) -> (Vector2<f64>, Vector2<f64>) {
        let h = &self.altitude_m;
        let last = h.len() - 1;
        if altitude_m <= h[0] {
            return (self.horizontal_mps[0], Vector2::zeros());
        }
        if altitude_m >= h[last] {
            return (self.horizontal_mps[last], Vector2::zeros());
        }
        // First breakpoint above the altitude; h[0] < altitude < h[last] puts it in 1..=last.
        let i = h.partition_point(|x| *x <= altitude_m);
        let (h0, h1) = (h[i - 1], h[i]);
        let (w0, w1) = (self.horizontal_mps[i - 1], self.horizontal_mps[i]);
        let slope = (w1 - w0) / (h1 - h0);
        (w0 + slope * (altitude_m - h0), slope)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> AltitudeTable {
        AltitudeTable::new(
            vec![0.0, 100.0, 300.0],
            &[0.0, 10.0, 10.0],
            &[2.0, 0.0, -4.0],
        )
        .unwrap()
    }

    #[test]
    fn interpolates_linearly_and_holds_outside() {
        let t = table();
        // Hand-computed: halfway up the first segment, a quarter up the second.
        let (w, s) = t.at(50.0);
        assert_eq!((w.x, w.y), (5.0, 1.0));
        assert_eq!((s.x, s.y), (0.1, -0.02));
        let (w, s) = t.at(150.0);
        assert_eq!((w.x, w.y), (10.0, -1.0));
        assert_eq!((s.x, s.y), (0.0, -0.02));
        // At a breakpoint: its value, the slope of the segment above.
        let (w, s) = t.at(100.0);
        assert_eq!((w.x, w.y, s.y), (10.0, 0.0, -0.02));
        assert_eq!(t.at(-5.0), (Vector2::new(0.0, 2.0), Vector2::zeros()));
        assert_eq!(t.at(1e4), (Vector2::new(10.0, -4.0), Vector2::zeros()));
    }

    #[test]
    fn rejects_bad_tables() {
        assert_eq!(
            AltitudeTable::new(vec![0.0], &[1.0], &[1.0]),
            Err(AltitudeTableError::TooShort(1))
        );
        assert_eq!(
            AltitudeTable::new(vec![0.0, 0.0], &[1.0, 1.0], &[1.0, 1.0]),
            Err(AltitudeTableError::NotIncreasing {
                index: 1,
                value: 0.0
            })
        );
        assert!(matches!(
            AltitudeTable::new(vec![0.0, 1.0], &[1.0], &[1.0, 1.0]),
            Err(AltitudeTableError::Lengths { .. })
        ));
    }
}
