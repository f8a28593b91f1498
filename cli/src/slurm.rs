//! `socnav slurm EXPERIMENT --out DIR`: an ablation as a SLURM job array — one task per shard
//! (`socnav ablate … --shard $SLURM_ARRAY_TASK_ID/N`, see [`crate::shard`]) and a merge job that
//! runs when every task has succeeded (`--dependency=afterok`). What SLURM users do for sweeps,
//! on the real scheduler: this module writes the batch scripts and calls `sbatch`.
//!
//! Files in DIR: `sweep.sbatch` (and `sweep.1.sbatch`, … when N exceeds the cluster's
//! `MaxArraySize`: each part an array of at most that many tasks, offset into the shards),
//! `merge.sbatch`, `slurm.json` (what was asked, to resubmit), `logs/` (one log per task), and
//! after `--submit` `jobs.json` (the job ids). `socnav slurm --resubmit-missing DIR` submits the
//! shards that have not written their results, and a new merge after them.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::{Deserialize, Serialize};

use crate::RunError;

/// What the sweep was asked to be.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepSpec {
    /// The experiment file, absolute.
    pub experiment: PathBuf,
    /// The output folder, absolute.
    pub out: PathBuf,
    /// Shards (array tasks).
    pub shards: usize,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` of each task (SLURM's formats, e.g. `01:00:00`).
    pub time: String,
    /// CPUs per task (also the task's `--threads`).
    pub cpus: usize,
    /// Most tasks running at once (`%K`).
    pub array_limit: usize,
    /// The socnav binary the tasks run, absolute.
    pub socnav: PathBuf,
    /// The folder the tasks run in (the repository).
    pub workdir: PathBuf,
}

fn shell_quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

impl SweepSpec {
    fn header(&self, name: &str, log: &str) -> String {
        let mut s = format!(
            "#!/bin/bash\n# Written by `socnav slurm`; submit with sbatch (or `socnav slurm … --submit`).\n\
             #SBATCH --job-name={name}\n#SBATCH --output={}\n#SBATCH --cpus-per-task={}\n#SBATCH --time={}\n",
            self.out.join("logs").join(log).display(),
            self.cpus,
            self.time
        );
        if let Some(p) = &self.partition {
            s.push_str(&format!("#SBATCH --partition={p}\n"));
        }
        s
    }

    /// A job array over `shards` (indices into the sweep's shards, in order) as one script:
    /// task k runs shard `shards[k]`.
    pub fn array_script(&self, shards: &[usize]) -> String {
        let list: Vec<String> = shards.iter().map(usize::to_string).collect();
        let mut s = self.header("socnav-sweep", "shard-%A_%a.out");
        s.push_str(&format!("#SBATCH --array=0-{}%{}\n", shards.len() - 1, self.array_limit));
        s.push_str(&format!(
            "set -euo pipefail\ncd {}\nSHARDS=({})\nSHARD=${{SHARDS[$SLURM_ARRAY_TASK_ID]}}\n\
             exec {} ablate {} --out {} --shard \"$SHARD/{}\" --threads {}\n",
            shell_quote(&self.workdir),
            list.join(" "),
            shell_quote(&self.socnav),
            shell_quote(&self.experiment),
            shell_quote(&self.out),
            self.shards,
            self.cpus
        ));
        s
    }

    /// The merge job.
    pub fn merge_script(&self) -> String {
        let mut s = self.header("socnav-merge", "merge-%j.out");
        s.push_str(&format!(
            "set -euo pipefail\ncd {}\nexec {} merge {}\n",
            shell_quote(&self.workdir),
            shell_quote(&self.socnav),
            shell_quote(&self.out)
        ));
        s
    }
}

/// The job ids of a submitted sweep.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Submitted {
    /// One per array part.
    pub arrays: Vec<String>,
    /// The merge job.
    pub merge: String,
}

/// The cluster's `MaxArraySize` (`scontrol show config`), or SLURM's default 1001.
pub fn max_array_size() -> usize {
    Command::new("scontrol")
        .args(["show", "config"])
        .output()
        .ok()
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout).lines().find_map(|l| {
                let (k, v) = l.split_once('=')?;
                (k.trim() == "MaxArraySize").then(|| v.trim().parse().ok())?
            })
        })
        .unwrap_or(1001)
}

/// Writes the scripts for `spec` (the array cut into parts of at most `max_array` tasks);
/// returns the array scripts, in shard order, and the merge script.
pub fn write_scripts(spec: &SweepSpec, max_array: usize) -> Result<(Vec<PathBuf>, PathBuf), RunError> {
    let io = |e: std::io::Error| RunError::Arguments(format!("writing into {}: {e}", spec.out.display()));
    std::fs::create_dir_all(spec.out.join("logs")).map_err(io)?;
    let all: Vec<usize> = (0..spec.shards).collect();
    let mut parts = Vec::new();
    for (k, chunk) in all.chunks(max_array.max(1)).enumerate() {
        let name = if k == 0 { "sweep.sbatch".to_owned() } else { format!("sweep.{k}.sbatch") };
        let path = spec.out.join(name);
        std::fs::write(&path, spec.array_script(chunk)).map_err(io)?;
        parts.push(path);
    }
    let merge = spec.out.join("merge.sbatch");
    std::fs::write(&merge, spec.merge_script()).map_err(io)?;
    let json = serde_json::to_string_pretty(spec).map_err(|e| RunError::Arguments(e.to_string()))?;
    std::fs::write(spec.out.join("slurm.json"), json).map_err(io)?;
    Ok((parts, merge))
}

/// `sbatch --parsable ARGS SCRIPT`: the job id.
fn sbatch(args: &[String], script: &Path) -> Result<String, RunError> {
    let out = Command::new("sbatch").arg("--parsable").args(args).arg(script).output().map_err(|e| {
        RunError::Arguments(format!(
            "sbatch: {e} (is SLURM installed here? scripts/slurm-local.sh up starts a local cluster)"
        ))
    })?;
    if !out.status.success() {
        return Err(RunError::Arguments(format!(
            "sbatch {}: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    // `--parsable` prints `id` or `id;cluster`.
    let text = String::from_utf8_lossy(&out.stdout);
    Ok(text.trim().split(';').next().unwrap_or_default().to_owned())
}

/// Submits the array parts, then the merge after all of them; writes `jobs.json`.
pub fn submit(spec: &SweepSpec, parts: &[PathBuf], merge: &Path) -> Result<Submitted, RunError> {
    let arrays = parts.iter().map(|p| sbatch(&[], p)).collect::<Result<Vec<_>, _>>()?;
    let merge = sbatch(&[format!("--dependency=afterok:{}", arrays.join(":"))], merge)?;
    let jobs = Submitted { arrays, merge };
    let json = serde_json::to_string_pretty(&jobs).map_err(|e| RunError::Arguments(e.to_string()))?;
    std::fs::write(spec.out.join("jobs.json"), json)
        .map_err(|e| RunError::Arguments(format!("{}: {e}", spec.out.display())))?;
    Ok(jobs)
}

/// The shards of the sweep in `out` that have not written their results.
pub fn missing_shards(spec: &SweepSpec) -> Vec<usize> {
    let dir = crate::shard::shard_dir(&spec.out);
    (0..spec.shards)
        .filter(|i| !(dir.join(format!("{i}.json")).is_file() && dir.join(format!("{i}.csv")).is_file()))
        .collect()
}

/// `--resubmit-missing DIR`: an array of the missing shards and a new merge after it; `None`
/// when nothing is missing.
pub fn resubmit_missing(out: &Path) -> Result<Option<(Vec<usize>, Submitted)>, RunError> {
    let file = out.join("slurm.json");
    let text = std::fs::read_to_string(&file).map_err(|e| {
        RunError::Arguments(format!("{}: {e} (not a `socnav slurm` folder?)", file.display()))
    })?;
    let spec: SweepSpec =
        serde_json::from_str(&text).map_err(|e| RunError::Arguments(format!("{}: {e}", file.display())))?;
    let missing = missing_shards(&spec);
    if missing.is_empty() {
        return Ok(None);
    }
    let max = max_array_size().max(1);
    let mut parts = Vec::new();
    for (k, chunk) in missing.chunks(max).enumerate() {
        let path = spec.out.join(format!("resubmit.{k}.sbatch"));
        std::fs::write(&path, spec.array_script(chunk))
            .map_err(|e| RunError::Arguments(format!("{}: {e}", path.display())))?;
        parts.push(path);
    }
    let jobs = submit(&spec, &parts, &spec.out.join("merge.sbatch"))?;
    Ok(Some((missing, jobs)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(dir: &Path, shards: usize) -> SweepSpec {
        SweepSpec {
            experiment: "/x/exp.toml".into(),
            out: dir.to_owned(),
            shards,
            partition: Some("short".into()),
            time: "00:30:00".into(),
            cpus: 2,
            array_limit: 4,
            socnav: "/bin/socnav".into(),
            workdir: "/repo".into(),
        }
    }

    #[test]
    fn an_array_larger_than_max_array_size_is_split_and_every_shard_runs_once() {
        let tmp = tempfile::tempdir().unwrap();
        let s = spec(tmp.path(), 7);
        let (parts, merge) = write_scripts(&s, 3).unwrap();
        assert_eq!(parts.len(), 3);
        let texts: Vec<String> = parts.iter().map(|p| std::fs::read_to_string(p).unwrap()).collect();
        assert!(
            texts[0].contains("#SBATCH --array=0-2%4") && texts[0].contains("SHARDS=(0 1 2)"),
            "{}",
            texts[0]
        );
        assert!(
            texts[2].contains("#SBATCH --array=0-0%4") && texts[2].contains("SHARDS=(6)"),
            "{}",
            texts[2]
        );
        for t in &texts {
            assert!(
                t.contains("--shard \"$SHARD/7\" --threads 2") && t.contains("#SBATCH --partition=short"),
                "{t}"
            );
        }
        assert!(std::fs::read_to_string(merge).unwrap().contains("merge '"));
        assert_eq!(missing_shards(&s), (0..7).collect::<Vec<_>>());
    }
}
