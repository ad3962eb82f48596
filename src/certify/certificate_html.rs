//! The certificate as one self-contained HTML file (figures inline, no external resource: no
//! script, font, stylesheet or image from elsewhere), made from its Markdown
//! ([`super::certificate_render`]) by pulldown-cmark (CommonMark, tables, `$…$` math), the
//! math as MathML Core by pulldown-latex, which browsers render natively. The HTML is also
//! well-formed XML (every element closed), so tests can parse it.

use super::certificate::Certificate;
use super::certificate_render::PASS;
use pulldown_cmark::Event;

impl Certificate {
    /// One self-contained HTML file: the Markdown's content, figures inline.
    pub fn html(&self) -> String {
        let md = self.markdown();
        let figures: Vec<(&str, &str)> = self
            .figures
            .iter()
            .map(|f| (f.file, f.svg.as_str()))
            .collect();
        let body = markdown_to_html(&md, &figures);
        let status = if self.certified() { "pass" } else { "fail" };
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n\
             <title>impactless certificate: {}</title>\n<style>\n{CSS}</style>\n</head>\n\
             <body class=\"{status}\">\n<main>\n{body}</main>\n</body>\n</html>\n",
            escape(&self.verdict())
        )
    }
}

const CSS: &str = "body { font-family: sans-serif; margin: 0; color: #111; background: #fff; }
main { max-width: 1200px; margin: 0 auto; padding: 1em 2em; }
h1 { border-bottom: 2px solid #444; }
h2 { border-bottom: 1px solid #bbb; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; vertical-align: top; text-align: left; }
th { background: #eee; }
code { font-family: monospace; background: #f4f4f4; overflow-wrap: anywhere; }
td.pass { background: #d8f5d8; color: #0a5a0a; font-weight: bold; }
td.fail, p.fail, strong.fail { background: #ffd6d6; color: #b00000; font-weight: bold; }
p.verdict { font-size: 1.3em; padding: 0.5em; border: 2px solid; }
body.pass p.verdict { background: #d8f5d8; color: #0a5a0a; }
body.fail p.verdict { background: #ffd6d6; color: #b00000; }
figure { margin: 1em 0; }
figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-style: italic; }
";

/// Escapes HTML text.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The MathML of the LaTeX `tex` (pulldown-latex, MathML Core: rendered by the browser, no
/// script or font from elsewhere); `None` if it is not LaTeX pulldown-latex reads.
pub fn mathml(tex: &str, display: bool) -> Option<String> {
    use pulldown_latex::{config::DisplayMode, push_mathml, Parser, RenderConfig, Storage};
    let storage = Storage::new();
    let events: Vec<_> = Parser::new(tex, &storage).collect();
    if events.iter().any(Result::is_err) {
        return None;
    }
    let config = RenderConfig {
        display_mode: if display {
            DisplayMode::Block
        } else {
            DisplayMode::Inline
        },
        ..RenderConfig::default()
    };
    let mut out = String::new();
    push_mathml(&mut out, events.into_iter(), config).ok()?;
    Some(space_attributes(&out))
}

/// `markup` made well-formed XML where pulldown-latex 0.7 leaves it to HTML's error recovery:
/// a space between an attribute's closing quote and the next attribute (it writes
/// `stretchy="true"minsize="1.2em"` for `\big(`), and `<`, `>` of the text escaped (it writes
/// `<mo><</mo>` for `<`). The certificate is also well-formed XML.
fn space_attributes(markup: &str) -> String {
    let mut out = String::with_capacity(markup.len() + 16);
    let (mut in_tag, mut in_value, mut closed) = (false, false, false);
    let mut chars = markup.chars().peekable();
    while let Some(c) = chars.next() {
        if closed && c.is_ascii_alphabetic() {
            out.push(' ');
        }
        closed = false;
        match c {
            '<' if !in_tag => {
                if chars
                    .peek()
                    .is_some_and(|n| n.is_ascii_alphabetic() || *n == '/')
                {
                    in_tag = true;
                } else {
                    out.push_str("&lt;");
                    continue;
                }
            }
            '>' if !in_tag => {
                out.push_str("&gt;");
                continue;
            }
            '>' if !in_value => in_tag = false,
            '"' if in_tag => {
                closed = in_value;
                in_value = !in_value;
            }
            _ => {}
        }
        out.push(c);
    }
    out
}

/// The text of the events between a start tag at `events[i]` and its end, if they are all
/// text.
fn text_inside(events: &[Event<'_>], i: usize) -> String {
    let mut s = String::new();
    for e in &events[i + 1..] {
        match e {
            Event::Text(t) | Event::Code(t) => s.push_str(t),
            Event::Start(_) => {}
            Event::End(_) => break,
            _ => {}
        }
    }
    s
}

/// The HTML of the certificate's Markdown (pulldown-cmark: CommonMark with tables and
/// `$…$` math): math as MathML; a paragraph that is only `![caption](file)` becomes the
/// inline SVG of `file` from `figures`; the verdict paragraph, the result cells and the
/// FAILED marks get the classes the stylesheet colours; raw HTML in the text is shown as
/// text (the certificate loads and runs nothing).
fn markdown_to_html(md: &str, figures: &[(&str, &str)]) -> String {
    use pulldown_cmark::{html, CowStr, Options, Parser, Tag, TagEnd};
    let options = Options::ENABLE_TABLES | Options::ENABLE_MATH;
    let events: Vec<Event<'_>> = Parser::new_ext(md, options).collect();
    let mut out: Vec<Event<'_>> = Vec::with_capacity(events.len());
    let raw = |s: String| Event::Html(CowStr::from(s));
    // A body cell opened as raw HTML (with its class) closes so too.
    let mut raw_cell_end = false;
    let mut i = 0;
    while i < events.len() {
        match &events[i] {
            Event::Start(Tag::Paragraph) => {
                if let Some((figure, used)) = figure_paragraph(&events, i, figures) {
                    out.push(raw(figure));
                    i += used;
                    continue;
                }
                let verdict = matches!(events.get(i + 1), Some(Event::Start(Tag::Strong)))
                    && matches!(events.get(i + 2), Some(Event::Text(t))
                        if t.starts_with("CERTIFIED") || t.starts_with("FAILED:"));
                out.push(if verdict {
                    raw("<p class=\"verdict\">".into())
                } else {
                    events[i].clone()
                });
            }
            Event::Start(Tag::TableCell) => {
                let class = cell_class(&events, i, &out);
                match class {
                    Some(c) => {
                        out.push(raw(format!("<td class=\"{c}\">")));
                        raw_cell_end = true;
                    }
                    _ => out.push(events[i].clone()),
                }
            }
            Event::Start(Tag::Strong) if matches!(events.get(i + 1), Some(Event::Text(t)) if &**t == "FAILED") =>
            {
                out.push(raw("<strong class=\"fail\">".into()));
                out.push(events[i + 1].clone());
                out.push(raw("</strong>".into()));
                i += 3;
                continue;
            }
            Event::InlineMath(tex) | Event::DisplayMath(tex) => {
                let display = matches!(events[i], Event::DisplayMath(_));
                out.push(match mathml(tex, display) {
                    Some(m) => Event::InlineHtml(CowStr::from(m)),
                    None => Event::Code(tex.clone()),
                });
            }
            // The writer's cell count only aligns columns; none is aligned.
            Event::End(TagEnd::TableCell) if raw_cell_end => {
                out.push(raw("</td>".into()));
                raw_cell_end = false;
            }
            Event::Html(t) | Event::InlineHtml(t) => out.push(Event::Text(t.clone())),
            e => out.push(e.clone()),
        }
        i += 1;
    }
    let mut html_out = String::new();
    html::push_html(&mut html_out, out.into_iter());
    html_out
}

/// When `events[i]` opens a paragraph that is exactly one image `![caption](file)`: the
/// figure's HTML (the inline SVG of `file` from `figures`, or the caption alone) and how many
/// events it replaces.
fn figure_paragraph(
    events: &[Event<'_>],
    i: usize,
    figures: &[(&str, &str)],
) -> Option<(String, usize)> {
    use pulldown_cmark::{Tag, TagEnd};
    let Some(Event::Start(Tag::Image { dest_url, .. })) = events.get(i + 1) else {
        return None;
    };
    let close = events[i + 1..]
        .iter()
        .position(|e| matches!(e, Event::End(TagEnd::Image)))?;
    if !matches!(
        events.get(i + 2 + close),
        Some(Event::End(TagEnd::Paragraph))
    ) {
        return None;
    }
    let caption = text_inside(events, i + 1);
    let file: &str = dest_url;
    let html = match figures.iter().find(|(f, _)| *f == file) {
        Some((_, svg)) => format!(
            "<figure>\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
            inline_svg(svg),
            escape(&caption)
        ),
        None => format!("<p>{}</p>\n", escape(&caption)),
    };
    Some((html, close + 3))
}

/// The class of the body cell `events[i]` opens: `pass` for a certified result, `fail` for a
/// FAILED one; header cells (as `out` so far shows) keep the writer's `<th>`.
fn cell_class(events: &[Event<'_>], i: usize, out: &[Event<'_>]) -> Option<&'static str> {
    use pulldown_cmark::{Tag, TagEnd};
    let class = match (events.get(i + 1), events.get(i + 2)) {
        (Some(Event::Text(t)), Some(Event::End(TagEnd::TableCell))) if &**t == PASS => Some("pass"),
        (Some(Event::Start(Tag::Strong)), Some(Event::Text(t))) if &**t == "FAILED" => Some("fail"),
        _ => None,
    };
    let in_head = out.iter().rev().find_map(|e| match e {
        Event::Start(Tag::TableHead) => Some(true),
        Event::End(TagEnd::TableHead) | Event::Start(Tag::Table(_)) => Some(false),
        _ => None,
    });
    class.filter(|_| in_head == Some(false))
}

/// An SVG document as an element of the HTML: the namespace declaration is implied there.
fn inline_svg(svg: &str) -> String {
    let svg = svg.trim_start();
    let svg = match svg.strip_prefix("<?xml") {
        Some(rest) => rest.split_once("?>").map_or(rest, |(_, r)| r).trim_start(),
        None => svg,
    };
    svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn math_becomes_mathml_with_spaced_attributes() {
        let m = mathml(r"c_0 = \big(\partial(C\dot y)/\partial y\big)\dot y", false).unwrap();
        assert!(m.starts_with("<math"), "{m}");
        assert!(!m.contains("\"true\"minsize"), "{m}");
        assert!(m.contains("stretchy=\"true\" minsize"), "{m}");
        assert_eq!(
            space_attributes("<a b=\"1\"c=\"2\">x\"y</a>"),
            "<a b=\"1\" c=\"2\">x\"y</a>"
        );
        assert_eq!(
            space_attributes("<mo><</mo><mo>></mo>"),
            "<mo>&lt;</mo><mo>&gt;</mo>"
        );
        assert!(
            mathml(r"\frac{1}{", false).is_none(),
            "unbalanced braces are refused"
        );
    }

    #[test]
    fn the_certificates_markdown_keeps_its_marks_in_html() {
        let md = "# T\n\n**CERTIFIED: all 2 properties pass.**\n\n| a | result |\n|---|---|\n\
                  | x \\| y | certified |\n| z | **FAILED** |\n\nraw <b>bold</b> and $x^2$\n";
        let html = markdown_to_html(md, &[]);
        assert!(
            html.contains("<p class=\"verdict\"><strong>CERTIFIED"),
            "{html}"
        );
        assert!(
            html.contains("<td>x | y</td><td class=\"pass\">certified</td>"),
            "{html}"
        );
        assert!(
            html.contains("<td class=\"fail\"><strong class=\"fail\">FAILED</strong></td>"),
            "{html}"
        );
        assert!(html.contains("raw &lt;b&gt;bold&lt;/b&gt;"), "{html}");
        assert!(html.contains("<math"), "{html}");
    }
}
