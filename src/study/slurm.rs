//! `granular study slurm`: a Slurm job array over the study's runs and a
//! collect job that waits for it (`afterok`).

use super::plan::Study;
use super::{StudyError, create_dir, write_file};
use std::path::{Path, PathBuf};

/// What the job scripts ask of Slurm.
#[derive(Clone, Debug)]
pub struct SlurmOptions {
    pub partition: Option<String>,
    /// Time limit per array task, e.g. `02:00:00`.
    pub time: Option<String>,
    /// Runs per array task (the task runs them `cpus_per_task` at once).
    pub runs_per_task: usize,
    pub cpus_per_task: usize,
    /// The `granular` binary the tasks call.
    pub binary: PathBuf,
    /// Working directory of the jobs (holds the study and scenario files).
    pub workdir: PathBuf,
}

/// The scripts written, and the array size.
#[derive(Clone, Debug)]
pub struct SlurmJob {
    pub array: PathBuf,
    pub collect: PathBuf,
    pub tasks: usize,
}

/// Writes `job.sbatch` (the array) and `collect.sbatch` in the study's folder.
pub fn write_job(study: &Study, options: &SlurmOptions) -> Result<SlurmJob, StudyError> {
    let runs = study.runs().len();
    let tasks = runs.div_ceil(options.runs_per_task.max(1)).max(1);
    let logs = options.workdir.join(&study.out_dir).join("slurm");
    create_dir(&logs)?;
    let exe = quote(&options.binary);
    let file = quote(&study.path);
    let array_body = format!(
        "{exe} study run {file} --quiet --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" --task \"$SLURM_ARRAY_TASK_ID\" --tasks {tasks}\n"
    );
    let array_header = format!(
        "#SBATCH --array=0-{}\n#SBATCH --cpus-per-task={}\n#SBATCH --output={}\n",
        tasks - 1,
        options.cpus_per_task,
        logs.join("run_%A_%a.out").display()
    );
    let job = SlurmJob {
        array: study.out_dir.join("job.sbatch"),
        collect: study.out_dir.join("collect.sbatch"),
        tasks,
    };
    let collect_header = format!(
        "#SBATCH --output={}\n",
        logs.join("collect_%j.out").display()
    );
    let collect_body = format!("{exe} study collect {file}\n");
    let script =
        |kind: &str, header: &str, body: &str| script_text(study, options, kind, header, body);
    write_file(&job.array, &script("run", &array_header, &array_body))?;
    write_file(
        &job.collect,
        &script("collect", &collect_header, &collect_body),
    )?;
    Ok(job)
}

/// A batch script: the common `#SBATCH` lines, `header`, then `body`.
fn script_text(
    study: &Study,
    options: &SlurmOptions,
    kind: &str,
    header: &str,
    body: &str,
) -> String {
    let mut s = format!(
        "#!/bin/bash\n# granular study {kind} of {}, written by `granular study slurm`.\n",
        study.path.display()
    );
    s += &format!("#SBATCH --job-name=study-{}-{kind}\n", study.name);
    s += &format!("#SBATCH --chdir={}\n", options.workdir.display());
    if let Some(p) = &options.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(t) = &options.time {
        s += &format!("#SBATCH --time={t}\n");
    }
    s += header;
    s += "set -euo pipefail\n";
    s += body;
    s
}

/// Submits the array, then the collect job with `--dependency=afterok`;
/// returns both job ids.
pub fn submit(job: &SlurmJob) -> Result<(String, String), StudyError> {
    let array = sbatch(&[], &job.array)?;
    let collect = sbatch(&[format!("--dependency=afterok:{array}")], &job.collect)?;
    Ok((array, collect))
}

/// `sbatch --parsable ARGS SCRIPT`; returns the job id.
fn sbatch(args: &[String], script: &Path) -> Result<String, StudyError> {
    let out = std::process::Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .map_err(|e| StudyError::BadArgument(format!("cannot run sbatch: {e}")))?;
    if !out.status.success() {
        return Err(StudyError::BadArgument(format!(
            "sbatch {} failed: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    Ok(text
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string())
}

/// A path in single quotes for the shell.
fn quote(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', "'\\''"))
}
