//! Point markers of the sweep figure: one colour and one shape per series, the same
//! in the plot and in its legend.
//!
//! Every shape is composed of plotters' own elements (circles, rectangles, polygons,
//! paths and its cross), offset from the marker's position, except the plus: plotters
//! has no plus marker, and drawing one from two thick paths would rasterise its arms
//! differently, so `PlusArms` draws the two lines itself.

use plotters::coord::CoordTranslate;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// Colour cycle for sweep series (the "tab10" palette).
pub(super) const SERIES_COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Marker shapes cycled through by sweep series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Shape {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
    Plus,
}

/// The shapes in the order series get them.
pub(super) const SHAPES: [Shape; 6] = [
    Shape::Circle,
    Shape::Square,
    Shape::Triangle,
    Shape::Diamond,
    Shape::Cross,
    Shape::Plus,
];

/// The colour and shape of series `index`.
pub(super) fn series_style(index: usize) -> (RGBColor, Shape) {
    (
        SERIES_COLORS[index % SERIES_COLORS.len()],
        SHAPES[index % SHAPES.len()],
    )
}

/// Draws a marker of `shape` and `size` (its radius in pixels) at `at`, in the
/// coordinates of `area` (a chart's plotting area or a pixel area).
pub(super) fn draw_marker<DB, CT>(
    area: &DrawingArea<DB, CT>,
    at: CT::From,
    shape: Shape,
    size: i32,
    color: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend,
    CT: CoordTranslate,
{
    let s = size;
    let fill = color.filled();
    let outline = BLACK.mix(0.6).stroke_width(1);
    let thick = color.stroke_width(3);
    let origin = EmptyElement::at(at);
    match shape {
        Shape::Circle => area.draw(
            &(origin
                + Circle::new((0, 0), s as u32, fill)
                + Circle::new((0, 0), s as u32, outline)),
        ),
        Shape::Square => {
            let r = s * 85 / 100;
            area.draw(
                &(origin
                    + Rectangle::new([(-r, -r), (r, r)], fill)
                    + Rectangle::new([(-r, -r), (r, r)], outline)),
            )
        }
        Shape::Triangle => {
            let corners = [(0, -s - 1), (s, s * 3 / 4), (-s, s * 3 / 4)];
            area.draw(&(origin + Polygon::new(corners, fill) + closed_path(&corners, outline)))
        }
        Shape::Diamond => {
            let r = s + 1;
            let corners = [(0, -r), (r, 0), (0, r), (-r, 0)];
            area.draw(&(origin + Polygon::new(corners, fill) + closed_path(&corners, outline)))
        }
        Shape::Cross => area.draw(&(origin + Cross::new((0, 0), s * 8 / 10, thick))),
        Shape::Plus => area.draw(
            &(origin
                + PlusArms {
                    size: s,
                    style: thick,
                }),
        ),
    }
}

/// The outline of a polygon: its corners and the first one again.
fn closed_path(corners: &[BackendCoord], style: ShapeStyle) -> PathElement<BackendCoord> {
    let closed: Vec<BackendCoord> = corners.iter().chain(corners.first()).copied().collect();
    PathElement::new(closed, style)
}

/// The plus marker: a horizontal and a vertical line of `2 size` pixels through its
/// point, each drawn as one (thick) backend line.
struct PlusArms {
    size: i32,
    style: ShapeStyle,
}

impl<'a> PointCollection<'a, BackendCoord> for &'a PlusArms {
    type Point = BackendCoord;
    type IntoIter = std::iter::Once<BackendCoord>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once((0, 0))
    }
}

impl<DB: DrawingBackend> Drawable<DB> for PlusArms {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _parent_dim: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let s = self.size;
        backend.draw_line((x - s, y), (x + s, y), &self.style)?;
        backend.draw_line((x, y - s), (x, y + s), &self.style)
    }
}
