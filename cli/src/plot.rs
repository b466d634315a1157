//! The forces-against-time picture (like the paper's Fig. 8), drawn with plotters.

use std::path::Path;

use plotters::prelude::*;

/// Draws F1..F3 against t into an SVG string.
pub fn forces_svg(title: &str, t: &[f64], forces: &[[f64; 3]]) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 540)).into_drawing_area();
        draw(&root, title, t, forces).map_err(|e| format!("cannot draw the plot: {e}"))?;
        root.present().map_err(|e| format!("cannot draw the plot: {e}"))?;
    }
    Ok(svg)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    t: &[f64],
    forces: &[[f64; 3]],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (t0, t1) = match (t.first(), t.last()) {
        (Some(a), Some(b)) if b > a => (*a, *b),
        (Some(a), _) => (*a, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let (lo, hi) = forces.iter().flatten().fold((f64::MAX, f64::MIN), |(lo, hi), f| (lo.min(*f), hi.max(*f)));
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (0.0, 1.0) };
    let pad = ((hi - lo) * 0.08).max(1.0);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .x_desc("time t (s)")
        .y_desc("driving force (N)")
        .draw()?;
    let colours = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44)];
    for (i, colour) in colours.into_iter().enumerate() {
        let series = t.iter().zip(forces).map(|(t, f)| (*t, f[i]));
        chart
            .draw_series(LineSeries::new(series, colour.stroke_width(2)))?
            .label(format!("F{} (leg {})", i + 1, i + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Writes the SVG atomically.
pub fn write(path: &Path, svg: &str) -> Result<(), String> {
    rps3_atomic::write(path, svg).map_err(|e| format!("{}: cannot write the plot: {e}", path.display()))
}
