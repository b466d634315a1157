//! The pictures of `rpsgen solve --plot`: one panel per output group asked for (the forces
//! against time, like the paper's Fig. 8; the joint loads; the load pressures), drawn with
//! plotters.

use std::path::Path;

use plotters::prelude::*;

/// One panel: curves against time.
pub struct Panel {
    /// The y axis' description, with its unit.
    pub y_desc: String,
    /// One (label, values at every time) per curve.
    pub series: Vec<(String, Vec<f64>)>,
}

/// Panel height in pixels.
const PANEL_HEIGHT: u32 = 540;

/// Draws `panels` one above the other against `t` into an SVG string.
pub fn panels_svg(title: &str, t: &[f64], panels: &[Panel]) -> Result<String, String> {
    let mut svg = String::new();
    {
        let height = PANEL_HEIGHT * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (900, height)).into_drawing_area();
        let fail = |e: DrawingAreaErrorKind<_>| format!("cannot draw the plot: {e}");
        root.fill(&WHITE).map_err(fail)?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (k, (area, panel)) in areas.iter().zip(panels).enumerate() {
            let caption = if k == 0 { title } else { "" };
            draw(area, caption, t, panel).map_err(fail)?;
        }
        root.present().map_err(fail)?;
    }
    Ok(svg)
}

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    t: &[f64],
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (t0, t1) = match (t.first(), t.last()) {
        (Some(a), Some(b)) if b > a => (*a, *b),
        (Some(a), _) => (*a, *a + 1.0),
        _ => (0.0, 1.0),
    };
    let values = panel.series.iter().flat_map(|(_, v)| v.iter()).filter(|v| v.is_finite());
    let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(lo, hi), f| (lo.min(*f), hi.max(*f)));
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (0.0, 1.0) };
    let pad = ((hi - lo) * 0.08).max(1e-9 * hi.abs().max(1.0));
    let mut builder = ChartBuilder::on(area);
    if !title.is_empty() {
        builder.caption(title, ("sans-serif", 22));
    }
    let mut chart = builder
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
        .y_desc(panel.y_desc.as_str())
        .draw()?;
    let colours = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189)];
    for (i, (label, values)) in panel.series.iter().enumerate() {
        let colour = colours[i % colours.len()];
        let series = t.iter().zip(values).map(|(t, v)| (*t, *v));
        chart
            .draw_series(LineSeries::new(series, colour.stroke_width(2)))?
            .label(label.as_str())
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
