//! An animation's times as a glTF file holds them (CONVENTIONS.md, Files: f32, from 0): no
//! key before 0 s nor past f32, and no two sampled times that f32 rounds to one, as far
//! from 0 s a rate outruns f32's precision (at 1e6 s it tells times 0.0625 s apart). `run -o
//! out.glb` refused such a script where `check` had passed it. The times are those the bake
//! samples: every frame of the rate and every key ([`crate::anim::with_key_times`]).

use crate::lang::ast::Span;
use crate::lang::check::expr::Sink;
use crate::lang::check::program::AnimationDef;
use crate::lang::check::value::fmt_num;
use crate::lang::diag::LangError;

/// Reports the first time of `def` that a glTF file cannot hold; `time_spans` are its keys'
/// time expressions, by key (fewer for a retargeted clip, whose keys point at its file),
/// `fps_span` its rate's.
pub(crate) fn file_times(
    def: &AnimationDef,
    time_spans: &[Span],
    fps_span: Option<Span>,
    sink: &mut Sink,
) {
    let close = |w: &[crate::lang::check::program::KeyDef]| {
        w[1].time - w[0].time < crate::anim::MIN_KEY_GAP
    };
    if def.keys.is_empty() || def.keys.windows(2).any(close) {
        return; // no keys, or keys out of order or too close: reported
    }
    let span_of = |t: f64| {
        let k = def.keys.iter().position(|k| k.time == t)?;
        let written = time_spans.get(k).copied();
        Some(written.unwrap_or(def.keys[k].origin.span))
    };
    if let Some(e) = out_of_range(def, &span_of) {
        sink.errors.push(e);
    } else if let Some(e) = one_time(def, &span_of, time_spans, fps_span) {
        sink.errors.push(e);
    }
}

/// The error of a first key before 0 s or a last one past f32.
fn out_of_range(def: &AnimationDef, span_of: &dyn Fn(f64) -> Option<Span>) -> Option<LangError> {
    let (first, last) = (def.keys.first()?, def.keys.last()?);
    if first.time < 0.0 {
        return Some(LangError::Value {
            message: format!(
                "animation `{}` starts at {} s; a glTF file holds no time before 0 s",
                def.name,
                fmt_num(first.time)
            ),
            label: "a negative time".to_owned(),
            span: span_of(first.time).unwrap_or(first.origin.span).into(),
            help: Some(
                "start the animation at 0 s or later (move every key by as much)".to_owned(),
            ),
        });
    }
    if (last.time as f32).is_finite() {
        return None;
    }
    Some(LangError::Value {
        message: format!(
            "animation `{}` ends at {} s, past the largest time a glTF file holds ({:.1e} s)",
            def.name,
            fmt_num(last.time),
            f32::MAX
        ),
        label: "past f32".to_owned(),
        span: span_of(last.time).unwrap_or(last.origin.span).into(),
        help: Some(
            "times are in seconds (`ms` converts); a time this large is a slip of the exponent"
                .to_owned(),
        ),
    })
}

/// The error of the first two sampled times of `def` that are one time in f32, at the key
/// among them, else at the rate.
fn one_time(
    def: &AnimationDef,
    span_of: &dyn Fn(f64) -> Option<Span>,
    time_spans: &[Span],
    fps_span: Option<Span>,
) -> Option<LangError> {
    let (first, last) = (def.keys.first()?, def.keys.last()?);
    let fps = def
        .fps
        .unwrap_or(crate::lang::eval::core_backend::DEFAULT_FPS);
    let grid = crate::anim::FrameTimes::new(first.time, last.time, fps).ok()?;
    let keys: Vec<f64> = def.keys.iter().map(|k| k.time).collect();
    let times = crate::anim::with_key_times(grid, &keys);
    // Rounded to f32 as the glTF writer rounds them: distinct f64 times, one f32 time.
    let w = times.windows(2).find(|w| (w[1] as f32) <= (w[0] as f32))?;
    let at = w[1] as f32;
    let step = f32::from_bits(at.to_bits() + 1) - at;
    let (span, label) = match span_of(w[1]).or_else(|| span_of(w[0])) {
        Some(key) => (key, "a key there".to_owned()),
        None => match fps_span {
            Some(fps) => (fps, "sampled at this rate".to_owned()),
            None => (
                time_spans.last().copied().unwrap_or(last.origin.span),
                format!("sampled at the default {} fps up to here", fmt_num(fps)),
            ),
        },
    };
    Some(LangError::Value {
        message: format!(
            "animation `{}` samples frames at {} s and {} s, one time in a glTF file: f32 tells \
             times apart by {} s there",
            def.name,
            fmt_num(w[0]),
            fmt_num(w[1]),
            fmt_num(f64::from(step))
        ),
        label,
        span: span.into(),
        help: Some(
            "glTF holds times in f32, which loses precision away from 0 s: start the animation \
             nearer 0 s, lower its `fps`, or keep its keys further apart"
                .to_owned(),
        ),
    })
}
