//! [`OccupancyImage`]: a small top-down raster of the robot's surroundings.

use super::check::{all_finite, within_capacity};
use super::{CapacityError, CheckMessage, MessageFault, MAX_IMAGE_SIDE};
use crate::geometry::Vec2;

/// A row-major `width × height` grid of `u8` cells (0 = free, 255 = occupied; values between
/// are free for plugins to use as intensities), axis-aligned with the world frame.
///
/// Cell `(ix, iy)` covers `[origin.x + ix·res, origin.x + (ix+1)·res) × [origin.y + iy·res, …)`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct OccupancyImage {
    /// Time of the image, seconds since the episode start.
    pub time_s: f64,
    /// Number of columns (x), at most [`MAX_IMAGE_SIDE`].
    pub width: u32,
    /// Number of rows (y), at most [`MAX_IMAGE_SIDE`].
    pub height: u32,
    /// Side of one cell, m.
    pub resolution_m: f64,
    /// World position of the corner of cell (0, 0), m.
    pub origin: Vec2,
    /// Cells, row-major: index `iy * width + ix`.
    pub cells: [u8; MAX_IMAGE_SIDE * MAX_IMAGE_SIDE],
}

/// Value of an occupied cell.
pub const OCCUPIED: u8 = 255;

impl Default for OccupancyImage {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl OccupancyImage {
    /// A 0×0 image.
    pub const EMPTY: OccupancyImage = OccupancyImage {
        time_s: 0.0,
        width: 0,
        height: 0,
        resolution_m: 0.0,
        origin: Vec2::ZERO,
        cells: [0; MAX_IMAGE_SIDE * MAX_IMAGE_SIDE],
    };

    /// Value of an occupied cell.
    pub const OCCUPIED: u8 = OCCUPIED;

    /// Sets the geometry and clears every cell, or fails if a side exceeds the capacity.
    pub fn reshape(
        &mut self,
        width: usize,
        height: usize,
        resolution_m: f64,
        origin: Vec2,
    ) -> Result<(), CapacityError> {
        if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
            return Err(CapacityError { message: "OccupancyImage side", capacity: MAX_IMAGE_SIDE });
        }
        self.width = width as u32;
        self.height = height as u32;
        self.resolution_m = resolution_m;
        self.origin = origin;
        self.cells[..width * height].fill(0);
        Ok(())
    }

    /// Becomes a copy of `other`: its geometry and its valid cells, and only those (the cells
    /// past `width × height` are no part of the image, and a plain assignment copies all
    /// 16 KiB of them whatever the image's size).
    pub fn copy_from(&mut self, other: &OccupancyImage) {
        let n = other.columns() * other.rows();
        self.time_s = other.time_s;
        self.width = other.width;
        self.height = other.height;
        self.resolution_m = other.resolution_m;
        self.origin = other.origin;
        self.cells[..n].copy_from_slice(&other.cells[..n]);
    }

    /// The valid cells, row-major.
    pub fn data(&self) -> &[u8] {
        &self.cells[..self.columns() * self.rows()]
    }

    /// The valid cells, mutable.
    pub fn data_mut(&mut self) -> &mut [u8] {
        let n = self.columns() * self.rows();
        &mut self.cells[..n]
    }

    /// Number of columns (`width`, never more than the capacity).
    pub fn columns(&self) -> usize {
        (self.width as usize).min(MAX_IMAGE_SIDE)
    }

    /// Number of rows (`height`, never more than the capacity).
    pub fn rows(&self) -> usize {
        (self.height as usize).min(MAX_IMAGE_SIDE)
    }

    /// Cell value, or `None` outside the image.
    pub fn get(&self, ix: i64, iy: i64) -> Option<u8> {
        let (columns, rows) = (self.columns(), self.rows());
        if ix < 0 || iy < 0 || ix >= columns as i64 || iy >= rows as i64 {
            return None;
        }
        Some(self.cells[iy as usize * columns + ix as usize])
    }

    /// Cell containing a world point (may lie outside the image).
    pub fn cell_of(&self, p: Vec2) -> (i64, i64) {
        if self.resolution_m <= 0.0 {
            return (-1, -1);
        }
        (
            ((p.x - self.origin.x) / self.resolution_m).floor() as i64,
            ((p.y - self.origin.y) / self.resolution_m).floor() as i64,
        )
    }

    /// World position of the centre of a cell.
    pub fn cell_center(&self, ix: i64, iy: i64) -> Vec2 {
        Vec2::new(
            self.origin.x + (ix as f64 + 0.5) * self.resolution_m,
            self.origin.y + (iy as f64 + 0.5) * self.resolution_m,
        )
    }

    /// Value at a world point, `None` outside the image.
    pub fn at(&self, p: Vec2) -> Option<u8> {
        let (ix, iy) = self.cell_of(p);
        self.get(ix, iy)
    }
}

impl CheckMessage for OccupancyImage {
    fn check(&self) -> Result<(), MessageFault> {
        within_capacity("image.width", self.width, MAX_IMAGE_SIDE)?;
        within_capacity("image.height", self.height, MAX_IMAGE_SIDE)?;
        all_finite("image.time_s", &[self.time_s])?;
        all_finite("image.origin", &[self.origin.x, self.origin.y])?;
        all_finite("image.resolution_m", &[self.resolution_m])?;
        if self.width > 0 && self.height > 0 && self.resolution_m <= 0.0 {
            return Err(MessageFault::OutOfRange {
                field: "image.resolution_m",
                value: self.resolution_m,
                expected: "> 0",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_past_capacity_are_faults_not_panics() {
        let mut img = OccupancyImage::EMPTY;
        img.reshape(4, 4, 0.1, Vec2::ZERO).unwrap();
        assert_eq!(img.first_fault(), None);
        img.width = 100_000;
        img.height = 100_000;
        assert!(matches!(img.first_fault(), Some(MessageFault::OverCapacity { field: "image.width", .. })));
        assert_eq!(img.data().len(), MAX_IMAGE_SIDE * MAX_IMAGE_SIDE);
        assert_eq!(img.get(MAX_IMAGE_SIDE as i64 - 1, MAX_IMAGE_SIDE as i64 - 1), Some(0));
        img.reshape(4, 4, 0.0, Vec2::ZERO).unwrap();
        assert!(matches!(img.first_fault(), Some(MessageFault::OutOfRange { .. })));
    }

    #[test]
    fn cell_lookup_round_trips() {
        let mut img = OccupancyImage::EMPTY;
        img.reshape(10, 8, 0.5, Vec2::new(-2.5, -2.0)).unwrap();
        let (ix, iy) = img.cell_of(Vec2::new(0.1, 0.1));
        assert_eq!((ix, iy), (5, 4));
        let c = img.cell_center(ix, iy);
        assert_eq!(img.cell_of(c), (ix, iy));
        assert_eq!(img.get(10, 0), None);
        assert!(img.reshape(200, 1, 0.1, Vec2::ZERO).is_err());
    }

    #[test]
    fn a_copy_is_the_image_whatever_its_size() {
        let mut small = OccupancyImage::EMPTY;
        small.reshape(3, 2, 0.25, Vec2::new(1.0, -1.0)).unwrap();
        small.data_mut().copy_from_slice(&[1, 2, 3, 4, 5, 255]);
        small.time_s = 2.5;
        let mut out = OccupancyImage::EMPTY;
        out.reshape(MAX_IMAGE_SIDE, MAX_IMAGE_SIDE, 0.1, Vec2::ZERO).unwrap();
        out.data_mut().fill(OCCUPIED);
        out.copy_from(&small);
        assert_eq!(
            (out.width, out.height, out.resolution_m, out.origin, out.time_s),
            (3, 2, 0.25, small.origin, 2.5)
        );
        assert_eq!(out.data(), small.data());
        assert_eq!(out.at(Vec2::new(1.6, -0.6)), Some(255));
        out.copy_from(&OccupancyImage::EMPTY);
        assert_eq!((out.width, out.height, out.data().len()), (0, 0, 0));
        assert_eq!(out.first_fault(), None);
    }
}
