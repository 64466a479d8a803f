//! The optional VLM judge (`opendexgrasp eval --vlm-judge`): a perceptual score 0–10 per
//! grasp from renders and the instruction, through `odg-annotate`'s OpenAI-compatible client
//! (its retries, timeouts and TLS settings).
//!
//! Per grasp one chat request: [`judge_prompt`] (object, instruction, the part the instruction
//! targets, the parts to avoid) and six PNG views, the grasp views palm, back and finger of
//! the posed Shadow Hand on the part-coloured object (`odg_data::GraspScene::grasp_views`,
//! as the annotator sees them) and the object-only views front, side and top. The answer must
//! hold a JSON object with a numeric `"score"` in [0, 10] ([`parse_score`]); any other answer
//! is retried like an invalid annotation. A grasp the judge cannot score keeps its other
//! metrics and records the judge's error; the tables average the scored grasps.
//!
//! This stands in for the paper's GPT-5-assisted perceptual score: a different model gives
//! different numbers, so a judge column is only comparable between rows judged by the same
//! model (recorded in `run.json`).

use std::cell::RefCell;

use odg_annotate::vlm::{VlmClient, VlmConfig};
use odg_core::GraspAction;
use odg_data::scene::grasp_key;
use odg_data::{GraspScene, HandContext, ObjectContext};
use odg_objects::pool::ObjectPool;
use odg_render::RenderConfig;

use crate::error::{EvalError, Result};
use crate::run::GraspJudge;
use crate::samples::{Sample, Target};

/// Side of every view sent to the judge, pixels (the annotator's default).
pub const JUDGE_VIEW_PX: u32 = 256;

/// The text of a judge request.
pub fn judge_prompt(sample: &Sample) -> String {
    let target = match &sample.target {
        Target::Parts(p) if !p.is_empty() => format!(
            "The instruction's target part: {} (the hand should hold the object there).",
            p.join(", ")
        ),
        Target::Parts(_) | Target::Any => "The instruction names no particular part.".to_string(),
    };
    let avoid = if sample.avoid_parts.is_empty() {
        String::new()
    } else {
        format!(
            " Parts the hand should not touch: {}.",
            sample.avoid_parts.join(", ")
        )
    };
    format!(
        "You judge a robot grasp. A Shadow Hand (grey) holds a {category} (coloured by part). \
         Instruction: \"{instruction}\". {target}{avoid}\n\
         The first three images show the grasp from the palm side, the back of the hand and \
         beyond the fingertips; the last three show the object alone from the front, the side \
         and the top.\n\
         Score from 0 to 10 how well this grasp lets someone carry out the instruction: 10 = \
         a stable grasp on the right part in a pose that suits the task, 5 = stable but on the \
         wrong part or in an awkward pose, 0 = the hand does not hold the object or touches \
         what it should avoid.\n\
         Answer with one JSON object and nothing else: {{\"score\": <number 0-10>, \
         \"reason\": \"<one sentence>\"}}",
        category = sample.category.replace('_', " "),
        instruction = sample.instruction,
    )
}

/// The score of a judge answer: a JSON object with a finite `"score"` in [0, 10], alone or
/// inside other text (a code fence, a sentence before it).
pub fn parse_score(content: &str) -> std::result::Result<f64, String> {
    let expected = "expected a JSON object {\"score\": <number 0-10>, \"reason\": \"...\"}";
    let value: serde_json::Value = serde_json::from_str(content.trim())
        .ok()
        .or_else(|| {
            let (a, b) = (content.find('{')?, content.rfind('}')?);
            (a < b)
                .then(|| serde_json::from_str(&content[a..=b]).ok())
                .flatten()
        })
        .ok_or_else(|| {
            let head: String = content.chars().take(80).collect();
            format!("no JSON object in the answer ({head:?}): {expected}")
        })?;
    let score = value
        .get("score")
        .ok_or_else(|| format!("no \"score\" in {value}: {expected}"))?;
    let v = score
        .as_f64()
        .ok_or_else(|| format!("\"score\" is {score}, not a number: {expected}"))?;
    if !(0.0..=10.0).contains(&v) {
        return Err(format!("\"score\" {v} is outside [0, 10]"));
    }
    Ok(v)
}

/// The VLM judge: renders each grasp and asks the model for a score.
pub struct VlmJudge {
    client: VlmClient,
    hand: HandContext,
    pool: ObjectPool,
    render: RenderConfig,
    /// The last object and its three object-only views (PNG): samples come grouped by
    /// object, so each object is prepared once.
    object: RefCell<Option<(String, ObjectContext, Vec<Vec<u8>>)>>,
}

impl VlmJudge {
    /// A judge over `config`'s endpoint; views of `view_px` pixels.
    pub fn try_new(config: VlmConfig, view_px: u32) -> Result<VlmJudge> {
        let client = VlmClient::try_new(config).map_err(|e| EvalError::Judge(e.to_string()))?;
        let render = RenderConfig::with_size(view_px);
        render
            .validate()
            .map_err(|e| EvalError::Judge(format!("view size {view_px} px: {e}")))?;
        let hand = HandContext::try_shadow_default().map_err(|e| EvalError::Hand(e.to_string()))?;
        Ok(VlmJudge {
            client,
            hand,
            pool: ObjectPool::builtin(),
            render,
            object: RefCell::new(None),
        })
    }

    /// The six PNG views of `grasp` on `sample`'s object (palm, back, finger, front, side,
    /// top).
    pub fn views(
        &self,
        sample: &Sample,
        index: usize,
        grasp: &GraspAction,
    ) -> std::result::Result<Vec<Vec<u8>>, String> {
        let mut cache = self.object.borrow_mut();
        if cache
            .as_ref()
            .is_none_or(|(id, _, _)| id != &sample.object_id)
        {
            let asset = self
                .pool
                .asset(&sample.object_id)
                .map_err(|e| e.to_string())?;
            let object = ObjectContext::try_new(asset).map_err(|e| e.to_string())?;
            let views = object
                .object_views(&self.render)
                .map_err(|e| e.to_string())?
                .iter()
                .map(|im| im.to_png().map_err(|e| e.to_string()))
                .collect::<std::result::Result<Vec<_>, _>>()?;
            *cache = Some((sample.object_id.clone(), object, views));
        }
        let (_, object, object_views) = cache.as_ref().expect("filled above");
        let key = grasp_key(&sample.object_id, index as u32, 0);
        let scene = GraspScene::try_new(&self.hand, object, &key, &grasp.to_vec())
            .map_err(|s| format!("{}: {}", s.what, s.reason))?;
        let mut png = Vec::with_capacity(6);
        for im in scene
            .grasp_views(object, &self.render)
            .map_err(|s| format!("{}: {}", s.what, s.reason))?
        {
            png.push(im.to_png().map_err(|e| e.to_string())?);
        }
        png.extend(object_views.iter().cloned());
        Ok(png)
    }
}

impl GraspJudge for VlmJudge {
    fn name(&self) -> String {
        let c = self.client.config();
        format!("vlm:{} @ {}", c.model, c.base_url)
    }

    fn score(
        &self,
        sample: &Sample,
        index: usize,
        grasp: &GraspAction,
    ) -> std::result::Result<f64, String> {
        let views = self.views(sample, index, grasp)?;
        let key = format!("{}#{index}", sample.key);
        self.client
            .chat_with_images(&key, &judge_prompt(sample), &views, parse_score)
            .map(|(score, _)| score)
            .map_err(|f| f.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::samples::{SplitSel, build_samples, default_instructions};
    use odg_annotate::test_server::{Reply, ScriptedServer};

    #[test]
    fn scores_are_parsed_strictly() {
        assert_eq!(parse_score("{\"score\": 7, \"reason\": \"ok\"}"), Ok(7.0));
        assert_eq!(
            parse_score("Here:\n```json\n{\"score\": 3.5, \"reason\": \"side\"}\n```"),
            Ok(3.5)
        );
        for (bad, needle) in [
            ("seven", "no JSON object"),
            ("{\"reason\": \"x\"}", "no \"score\""),
            ("{\"score\": \"high\"}", "not a number"),
            ("{\"score\": 11}", "outside [0, 10]"),
            ("{\"score\": -1}", "outside [0, 10]"),
        ] {
            let e = parse_score(bad).expect_err(bad);
            assert!(e.contains(needle), "{bad}: {e}");
        }
    }

    fn knife_sample() -> Sample {
        let pool = ObjectPool::builtin();
        build_samples(&pool, SplitSel::FuncSeen, &default_instructions(&pool))
            .into_iter()
            .find(|s| matches!(&s.target, Target::Parts(p) if !p.is_empty()))
            .expect("a functional sample with a target part")
    }

    /// A hand 12 cm beside the object, palm towards it.
    fn grasp() -> GraspAction {
        use odg_core::math::{Iso3, UnitQuat, Vec3};
        let pose = Iso3::from_parts(
            Vec3::new(0.12, 0.0, 0.0).into(),
            UnitQuat::from_scaled_axis(Vec3::new(0.0, 0.0, 0.5)),
        );
        GraspAction::from_pose(&pose, [0.1; 22])
    }

    #[test]
    fn the_judge_sends_the_instruction_and_six_views_and_retries_invalid_answers() {
        let server = ScriptedServer::start(vec![
            Reply::Content("I think it is fine".into()),
            Reply::Content("{\"score\": 6, \"reason\": \"holds the handle\"}".into()),
            Reply::Status(401),
        ])
        .expect("server");
        let mut config = VlmConfig::new(&server.base_url, "judge-model", None);
        config.backoff_base_s = 0.01;
        config.max_attempts = 3;
        let judge = VlmJudge::try_new(config, 64).expect("judge");
        assert_eq!(
            judge.name(),
            format!("vlm:judge-model @ {}", server.base_url)
        );
        let sample = knife_sample();
        let g = grasp();
        assert_eq!(judge.score(&sample, 0, &g), Ok(6.0), "retried once");
        assert_eq!(server.requests(), 2);
        let body: serde_json::Value =
            serde_json::from_str(&server.bodies()[1]).expect("a JSON body");
        assert_eq!(body["model"], "judge-model");
        let content = body["messages"][0]["content"].as_array().expect("parts");
        assert_eq!(content.len(), 7, "the prompt and six views");
        let text = content[0]["text"].as_str().expect("text");
        assert!(text.contains(&sample.instruction), "{text}");
        let Target::Parts(parts) = &sample.target else {
            unreachable!("chosen with a target part")
        };
        assert!(text.contains(&parts[0]), "{text}");
        for part in &content[1..] {
            let url = part["image_url"]["url"].as_str().expect("url");
            assert!(url.starts_with("data:image/png;base64,"), "{url:.40}");
        }
        // The grasp views differ between grasps; the object views do not.
        let other = GraspAction::from_pose(
            &odg_core::math::Iso3::translation(0.0, 0.13, 0.0),
            [0.3; 22],
        );
        let (a, b) = (
            judge.views(&sample, 0, &g).expect("views"),
            judge.views(&sample, 1, &other).expect("views"),
        );
        assert_ne!(a[0], b[0]);
        assert_eq!(a[3..], b[3..]);
        // A 4xx is not retried and names the status.
        let e = judge.score(&sample, 2, &g).expect_err("401");
        assert!(e.contains("401"), "{e}");
        assert_eq!(server.requests(), 3);
    }
}
