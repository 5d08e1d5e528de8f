//! Wall and floor looks (WORLD.md section 9): 8 for walls and 6 for floors, each a colour and a
//! low-contrast procedural pattern evaluated in the fragment shader from the world position.
//!
//! The original draws DMLab textures (`style_01`); these looks play the same part for
//! perception (episode-to-episode variety in walls and floor with fixed object colours) and
//! keep clear of the object colours (olive and blue boxes, red and green pads, grey pegs).
//! Patterns are kept low in contrast so they do not alias into noise at 64x64, and main
//! colours at most 0.7 so that faces lit head-on (ambient 0.8 + diffuse 0.6) do not saturate.

use bytemuck::{Pod, Zeroable};
use mujoban_sim::scene::{FLOOR_LOOKS, WALL_LOOKS};
use mujoban_sim::{Appearance, Material};

/// A procedural surface pattern; the numbers are the shader's pattern codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Pattern {
    /// One colour.
    Plain = 0,
    /// Staggered bricks with mortar lines (`scale`: brick height, metres).
    Bricks = 1,
    /// Horizontal bands on walls (`scale`: band period, metres).
    Stripes = 2,
    /// Vertical grooves on walls (`scale`: panel width, metres).
    Panels = 3,
    /// A checkerboard on the floor (`scale`: square side, metres).
    Checker = 4,
    /// Floor planks along x (`scale`: plank width, metres).
    Planks = 5,
    /// Floor tiles with grout lines (`scale`: tile side, metres).
    Tiles = 6,
}

/// One look: the main colour, the pattern's second colour, the pattern and its scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// Main colour, linear RGB in [0, 1].
    pub color: [f32; 3],
    /// Second colour of the pattern (mortar, grout, alternate squares).
    pub secondary: [f32; 3],
    /// The pattern.
    pub pattern: Pattern,
    /// Size of the pattern's repeat, metres.
    pub scale: f32,
}

const fn look(color: [f32; 3], secondary: [f32; 3], pattern: Pattern, scale: f32) -> Look {
    Look {
        color,
        secondary,
        pattern,
        scale,
    }
}

/// The 8 wall looks, indexed by [`Appearance::wall`].
pub const WALLS: [Look; WALL_LOOKS as usize] = [
    look([0.70, 0.62, 0.50], [0.59, 0.52, 0.42], Pattern::Bricks, 0.25), // sandstone bricks
    look([0.60, 0.30, 0.24], [0.50, 0.44, 0.40], Pattern::Bricks, 0.2),  // red bricks
    look([0.38, 0.48, 0.70], [0.32, 0.41, 0.60], Pattern::Stripes, 0.25), // blue paint
    look([0.70, 0.68, 0.62], [0.59, 0.57, 0.52], Pattern::Panels, 0.5),  // ivory panels
    look([0.55, 0.55, 0.56], [0.46, 0.46, 0.47], Pattern::Bricks, 0.5),  // grey stone blocks
    look([0.52, 0.40, 0.62], [0.44, 0.34, 0.53], Pattern::Panels, 0.25), // purple panels
    look([0.30, 0.58, 0.58], [0.25, 0.49, 0.49], Pattern::Stripes, 0.5), // teal bands
    look([0.56, 0.40, 0.32], [0.48, 0.34, 0.27], Pattern::Plain, 1.0),   // plain clay
];

/// The 6 floor looks, indexed by [`Appearance::floor`].
pub const FLOORS: [Look; FLOOR_LOOKS as usize] = [
    look([0.45, 0.45, 0.48], [0.40, 0.40, 0.43], Pattern::Checker, 1.0), // grey checker
    look([0.52, 0.40, 0.29], [0.45, 0.34, 0.25], Pattern::Planks, 0.25), // wood planks
    look([0.30, 0.32, 0.36], [0.25, 0.27, 0.31], Pattern::Tiles, 0.5),   // slate tiles
    look([0.68, 0.63, 0.52], [0.62, 0.57, 0.47], Pattern::Checker, 0.5), // sand checker
    look([0.60, 0.60, 0.58], [0.50, 0.50, 0.48], Pattern::Tiles, 1.0),   // concrete tiles
    look([0.36, 0.30, 0.40], [0.36, 0.30, 0.40], Pattern::Plain, 1.0),   // plain dusk
];

/// Number of entries of the shader's look table: 0 is "no pattern", then walls, then floors.
pub const LOOK_TABLE_LEN: usize = 16;

/// One entry of the shader's look table (std140-compatible: three `vec4<f32>`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuLook {
    /// Second colour in xyz.
    pub secondary: [f32; 4],
    /// x: pattern code, y: scale in metres.
    pub params: [f32; 4],
}

/// The shader's look table: entry 0 unused, `1 + w` wall look `w`, `1 + 8 + f` floor look `f`.
pub fn look_table() -> [GpuLook; LOOK_TABLE_LEN] {
    let mut table = [GpuLook::default(); LOOK_TABLE_LEN];
    for (i, l) in WALLS.iter().chain(FLOORS.iter()).enumerate() {
        let [r, g, b] = l.secondary;
        table[1 + i] = GpuLook {
            secondary: [r, g, b, 1.0],
            params: [l.pattern as u32 as f32, l.scale, 0.0, 0.0],
        };
    }
    table
}

/// The colour of `material` in an episode of `appearance`, and its entry in the look table
/// (0 for fixed-colour materials).
pub fn material_look(material: Material, appearance: Appearance) -> ([f32; 3], u32) {
    match material {
        Material::Wall => {
            let w = appearance.wall as usize % WALLS.len();
            (WALLS[w].color, 1 + w as u32)
        }
        Material::Floor => {
            let f = appearance.floor as usize % FLOORS.len();
            (FLOORS[f].color, 1 + WALLS.len() as u32 + f as u32)
        }
        other => (other.base_color(), 0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distance(a: [f32; 3], b: [f32; 3]) -> f32 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f32>()
            .sqrt()
    }

    #[test]
    fn looks_stay_clear_of_object_colours() {
        let objects = [
            Material::Box,
            Material::BoxOnPad,
            Material::Pad,
            Material::PadActive,
        ];
        for l in WALLS.iter().chain(FLOORS.iter()) {
            for m in objects {
                let d = distance(l.color, m.base_color());
                assert!(d > 0.25, "look {l:?} is {d} from {m:?}");
            }
        }
    }

    #[test]
    fn table_indices_match_materials() {
        let a = Appearance { wall: 3, floor: 2 };
        let table = look_table();
        let (color, wall) = material_look(Material::Wall, a);
        assert_eq!((color, wall), (WALLS[3].color, 4));
        assert_eq!(table[wall as usize].params[0], WALLS[3].pattern as u32 as f32);
        let (_, floor) = material_look(Material::Floor, a);
        assert_eq!(floor, 11);
        assert_eq!(table[floor as usize].params[1], FLOORS[2].scale);
        assert_eq!(material_look(Material::Pad, a), ([1.0, 0.0, 0.0], 0));
    }
}
