//! The VLM endpoint flags shared by `annotate --annotator vlm` and `eval --vlm-judge`: one
//! OpenAI-compatible chat-completions client, so one set of flags (each falls back to the
//! annotator's environment variables).

use odg_annotate::VlmConfig;
use odg_annotate::vlm::{ENV_API_KEY, ENV_BASE_URL, ENV_MODEL};
use std::path::PathBuf;

/// Where the VLM is and how hard to try it. Argument ids carry a `vlm_` prefix so the flags
/// flatten into commands that have their own `--model`.
#[derive(clap::Args, Debug, Clone)]
pub struct VlmArgs {
    /// VLM API base URL, e.g. http://127.0.0.1:8000/v1 (env OPENDEXGRASP_VLM_BASE_URL).
    #[arg(
        id = "vlm_base_url",
        long = "vlm-base-url",
        value_name = "URL",
        alias = "vlm-url"
    )]
    pub base_url: Option<String>,
    /// VLM model name (env OPENDEXGRASP_VLM_MODEL).
    #[arg(id = "vlm_model", long = "vlm-model")]
    pub model: Option<String>,
    /// VLM API key (env OPENDEXGRASP_VLM_API_KEY; none sends no Authorization header).
    #[arg(id = "vlm_api_key", long = "vlm-api-key")]
    pub api_key: Option<String>,
    /// Per-request timeout, seconds.
    #[arg(id = "vlm_timeout_s", long = "vlm-timeout-s", default_value_t = 120.0)]
    pub timeout_s: f64,
    /// Requests per grasp in all.
    #[arg(
        id = "vlm_max_attempts",
        long = "vlm-max-attempts",
        default_value_t = 5
    )]
    pub max_attempts: u32,
    /// First retry backoff, seconds (doubles per retry, capped at 30 s, jittered ×[0.5, 1)).
    #[arg(id = "vlm_backoff_s", long = "vlm-backoff-s", default_value_t = 1.0)]
    pub backoff_s: f64,
    /// PEM file of the CA an https VLM endpoint's certificate must chain to, instead of the
    /// public roots (a self-hosted server with a private or self-signed CA).
    #[arg(id = "vlm_ca_cert", long = "vlm-ca-cert", value_name = "PEM")]
    pub ca_cert: Option<PathBuf>,
}

fn env(name: &str) -> Option<String> {
    std::env::var(name).ok().filter(|v| !v.trim().is_empty())
}

impl VlmArgs {
    /// Whether a base URL or a model was given as a flag (not from the environment).
    pub fn any_flag_given(&self) -> bool {
        self.base_url.is_some() || self.model.is_some()
    }

    /// The client settings when both a base URL and a model are known (flags, else
    /// environment); `None` when either is missing.
    pub fn config(&self) -> Option<VlmConfig> {
        let url = self.base_url.clone().or_else(|| env(ENV_BASE_URL))?;
        let model = self.model.clone().or_else(|| env(ENV_MODEL))?;
        let key = self.api_key.clone().or_else(|| env(ENV_API_KEY));
        let mut c = VlmConfig::new(&url, &model, key);
        c.timeout_s = self.timeout_s;
        c.max_attempts = self.max_attempts;
        c.backoff_base_s = self.backoff_s;
        c.backoff_max_s = c.backoff_max_s.max(self.backoff_s);
        c.ca_cert_pem = self.ca_cert.clone();
        Some(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        vlm: VlmArgs,
    }

    #[test]
    fn flags_fill_the_client_settings_and_the_old_eval_spelling_is_accepted() {
        let cli = Cli::try_parse_from([
            "x",
            "--vlm-url",
            "http://127.0.0.1:9/v1/",
            "--vlm-model",
            "m",
            "--vlm-timeout-s",
            "7",
            "--vlm-backoff-s",
            "40",
        ])
        .unwrap();
        assert!(cli.vlm.any_flag_given());
        let c = cli.vlm.config().expect("url and model given");
        assert_eq!(c.base_url, "http://127.0.0.1:9/v1");
        assert_eq!(c.model, "m");
        assert_eq!(c.timeout_s, 7.0);
        assert_eq!(c.backoff_base_s, 40.0);
        assert!(
            c.backoff_max_s >= 40.0,
            "the cap never undercuts the first backoff"
        );
    }

    #[test]
    fn a_missing_model_gives_no_settings_when_the_environment_has_none() {
        if env(ENV_MODEL).is_some() {
            return; // the environment would supply it: nothing to check here
        }
        let cli = Cli::try_parse_from(["x", "--vlm-base-url", "http://127.0.0.1:9/v1"]).unwrap();
        assert!(cli.vlm.config().is_none());
    }
}
