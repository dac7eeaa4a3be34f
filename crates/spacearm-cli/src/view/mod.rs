//! `view.html`: a self-contained page that animates one run's arm beside linked plots of its
//! signals, and `index.html`, the page of a `paper` output listing every case (docs/viewer.md).
//!
//! The page is one HTML file with its script and style inlined (`assets/view.*`, put in by
//! `include_str!` at build time) and the run's data embedded as JSON with the frames in base64
//! ([`scene`]); its Content-Security-Policy (`default-src 'none'`) lets it load nothing from
//! anywhere, so it works offline and from any folder. The geometry is computed here with the
//! core's kinematics; the script only draws.
//!
//! [`render`] is a pure function of the model and the trajectory, so `spacearm view DIR` (which
//! reads them back from `scenario.toml` and `timeseries.csv`) writes the same page as
//! `run --view` and `paper`.

pub mod index;
pub mod scene;

use std::path::Path;

use anyhow::{Context, Result};
use spacearm::Model;
use spacearm::Trajectory;

/// File name of the viewer page in a run folder.
pub const VIEW: &str = "view.html";

const TEMPLATE: &str = include_str!("../../assets/view.html");
const SCRIPT: &str = include_str!("../../assets/view.js");
const STYLE: &str = include_str!("../../assets/view.css");

/// Links from a view to the pages around it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nav {
    /// A run folder on its own: no links.
    Alone,
    /// A case of a `paper` output: links to `../index.html` and `../report.html`.
    Paper,
}

/// Write `dir/view.html` for the run `traj` of `model`.
pub fn write(dir: &Path, model: &Model, traj: &Trajectory, nav: Nav) -> Result<()> {
    let path = dir.join(VIEW);
    let page = render(model, traj, nav)?;
    std::fs::write(&path, page).with_context(|| format!("cannot write `{}`", path.display()))
}

/// The page of the run `traj` of `model`.
pub fn render(model: &Model, traj: &Trajectory, nav: Nav) -> Result<String> {
    let scene = scene::build(model, traj)?;
    let frames = if scene.stride == 1 {
        format!("all {} samples shown", scene.samples)
    } else {
        let last = (scene.samples - 1) % scene.stride != 0;
        format!(
            "{} of {} samples shown (every {}{})",
            scene.frames,
            scene.samples,
            ordinal(scene.stride),
            if last { " and the last" } else { "" }
        )
    };
    let subtitle = format!(
        "{} link{} · {} s at {} Hz · {frames}",
        scene.n_links,
        if scene.n_links == 1 { "" } else { "s" },
        scene.duration,
        scene.output_rate,
    );
    // `</` may not appear inside a script element; `<\/` is the same JSON string
    let data = serde_json::to_string(&scene)
        .context("cannot serialize the view's data")?
        .replace("</", "<\\/");
    let nav = match nav {
        Nav::Alone => String::new(),
        Nav::Paper => "<nav><a href=\"../index.html\">all cases</a> · \
                       <a href=\"../report.html\">report</a></nav>"
            .to_string(),
    };
    Ok(fill(
        TEMPLATE,
        &[
            ("title", &escape(&model.name)),
            ("subtitle", &escape(&subtitle)),
            ("nav", &nav),
            ("style", STYLE),
            ("data", &data),
            ("script", SCRIPT),
        ],
    ))
}

/// "2nd", "5th", "21st" (of "every 5th sample"), for k ≥ 2.
fn ordinal(k: usize) -> String {
    let suffix = match (k % 10, k % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{k}{suffix}")
}

/// Replace each `{{key}}` of `template` by its value, in one pass: a value is never scanned for
/// keys, so a case name holding `{{data}}` stays as it is. An unknown key is left as it is.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let after = &rest[start + 2..];
        let value = after.find("}}").and_then(|end| {
            let key = &after[..end];
            values
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| (*v, end + 2))
        });
        match value {
            Some((v, used)) => {
                out.push_str(v);
                rest = &after[used..];
            }
            None => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// Escape text for HTML content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_replaces_each_key_once_and_never_inside_values() {
        let t = "<h1>{{title}}</h1>{{data}}{{unknown}}{{";
        let out = fill(t, &[("title", "{{data}}"), ("data", "D")]);
        assert_eq!(out, "<h1>{{data}}</h1>D{{unknown}}{{");
    }

    #[test]
    fn ordinals() {
        let got: Vec<String> = [2, 3, 4, 5, 11, 12, 13, 21, 22, 101, 112]
            .map(ordinal)
            .to_vec();
        assert_eq!(
            got,
            [
                "2nd", "3rd", "4th", "5th", "11th", "12th", "13th", "21st", "22nd", "101st",
                "112th"
            ]
        );
    }

    #[test]
    fn escape_covers_markup_and_quotes() {
        assert_eq!(escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
    }
}
