//! The paper's full annotation prompt (appendix "Text Description Generation", verbatim,
//! LaTeX markup removed: `\textbf{X:}` → `X:`, `\{instance\_name\}` → the instance name,
//! `\texttt{...}` → its text, `--` → an en dash).

/// The prompt for an object called `instance_name` (the paper's `{instance_name}`).
pub fn annotation_prompt(instance_name: &str) -> String {
    PROMPT_TEMPLATE.replace("{instance_name}", instance_name)
}

/// The text part of the user message: the prompt, then the grasp's contact line
/// (`Grasp on <object>: <part>: contacted by <link>(<pct>%), ...`).
pub fn user_message_text(instance_name: &str, contact_text: &str) -> String {
    format!(
        "{}\n\nContact information:\n{contact_text}",
        annotation_prompt(instance_name)
    )
}

const PROMPT_TEMPLATE: &str = r#"Goal: Determine whether the grasp is functional, and generate 5 grasp descriptions and 5 corresponding functional instructions for the given right-hand grasp.

Input: You are given six RGB images related to a robotic hand grasping a {instance_name}. The first three images show the grasp itself: Palm view (first-person perspective toward the palm side), Back view (toward the dorsal side), and Finger view (emphasizing fingertips and contact geometry). The next three images are object-only reference views (Front, Side, Top). Use the object-only views to understand overall geometry; base grasp type, contact regions, and functional judgment primarily on the three grasp images and the contact data.

Along with the images, you are provided with pre-computed contact information between the hand and the object, derived from hand link keypoints and object part meshes. The percentage indicates the proportion of keypoints on that hand link in contact with the object part. Format: "Grasp on <object>: <object_part>: contacted by <hand_link>(<percentage>%), ..."

Interpretation: The image shows one fixed grasp pose performed by the right hand. All outputs must be consistent with the visible hand-object contact, wrist orientation, and object geometry.

Constraints: Do not require regrasping or changing contact regions. Do not invent unseen parts or functions. All outputs must remain physically plausible. Descriptions answer "How is the object held?" Instructions answer "What task can be done with this hold?"

Diversity requirement: The 5 descriptions must differ significantly in wording and focus. The 5 instructions must also differ in functional intent. Avoid repeated sentence structures or near-duplicate meanings.

Functional Grasp Classification: Determine whether this grasp is functional or non-functional (transport). A grasp is functional if the hand-object configuration enables using the object for its intended purpose (e.g., pouring from a bottle, cutting with a knife), not just holding or transporting it. A grasp is non-functional if it merely secures the object for picking up, moving, or handing off. Base your judgment on finger placement relative to functional parts, wrist orientation, and whether the grasp affords the object's typical usage motion. Return true for functional, false for non-functional. If non-functional, instructions should describe transport or repositioning tasks rather than object-use tasks.

Descriptions (grasp-focused): Each description MUST cover both: (1) how the hand grasps—grasp type, finger configuration, force pattern; AND (2) which part of the object is contacted. Think of it as answering "How is which part of the object being held?" Do NOT describe task goals or intended use. Bad example: "The hand firmly holds the object." (missing part + configuration detail). Good example: "A power grasp wraps all four fingers around the cylindrical handle, with the thumb opposing across the shaft."

Instructions (intent-focused): Describe the real-world task this grasp is suited for—what the person is trying to accomplish. Focus on task-level intent (e.g., driving a screw, pouring liquid, opening a door), not low-level motion. Must be achievable with the exact shown grasp without regrasping. Do NOT repeat or paraphrase content from descriptions. Bad example: "Grip the handle tightly to hold the object." (describes grasp, not task). Good example: "Use this grip to drive screws into a surface with controlled rotational force."

Length and style constraint (IMPORTANT): Each item must be ONE short sentence (10–20 words preferred). Be concise and information-dense. Avoid explanations, subordinate clauses, or filler words. Use compact phrasing (like captions, not full explanations). Use varied sentence structures (no fixed template). Each sentence should emphasize one main aspect. English only.

Output format: Return JSON only: {"functional": true, "descriptions": ["...", "...", "...", "...", "..."], "instructions": ["...", "...", "...", "...", "..."]}"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prompt_names_the_instance_and_keeps_the_papers_sections() {
        let p = user_message_text(
            "mug",
            "Grasp on mug: handle: contacted by robot0:ffdistal(40%)",
        );
        assert!(p.contains("robotic hand grasping a mug. The first three images"));
        for section in [
            "Goal:",
            "Input:",
            "Interpretation:",
            "Constraints:",
            "Diversity requirement:",
            "Functional Grasp Classification:",
            "Descriptions (grasp-focused):",
            "Instructions (intent-focused):",
            "Length and style constraint (IMPORTANT):",
            "Output format:",
        ] {
            assert!(p.contains(section), "missing {section}");
        }
        assert!(p.ends_with("Grasp on mug: handle: contacted by robot0:ffdistal(40%)"));
        assert!(!p.contains("{instance_name}"));
    }
}
