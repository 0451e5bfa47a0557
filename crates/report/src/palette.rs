//! The one palette of the project's plots: the exported PNG/SVG plots and the GUI's scopes
//! colour series by the same index (joint j, or run k in an overlay), so `right_j3` is the
//! same colour in a file and in the window.

/// sRGB colours, index = joint (or run) number modulo the length. Mid-luminance hues, so a
/// line reads on the exported plots' white background and on the GUI's dark one alike.
pub const SERIES_RGB: [[u8; 3]; 8] = [
    [214, 39, 40],   // red
    [255, 127, 14],  // orange
    [44, 160, 44],   // green
    [31, 140, 220],  // blue
    [160, 110, 210], // purple
    [23, 180, 195],  // cyan
    [227, 119, 194], // pink
    [140, 140, 140], // grey
];

/// The colour of series `k` (wraps around).
pub const fn series_rgb(k: usize) -> [u8; 3] {
    SERIES_RGB[k % SERIES_RGB.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_distinct_and_wrap() {
        for (i, a) in SERIES_RGB.iter().enumerate() {
            for b in &SERIES_RGB[i + 1..] {
                let d: i32 = a
                    .iter()
                    .zip(b)
                    .map(|(&x, &y)| (x as i32 - y as i32).abs())
                    .sum();
                assert!(d > 60, "{a:?} and {b:?} are too close to tell apart");
            }
        }
        assert_eq!(series_rgb(SERIES_RGB.len() + 3), SERIES_RGB[3]);
    }
}
