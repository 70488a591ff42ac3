// Reading a study body (GET /studies/{id}): its factors, its array runs, its replicates.

export function isConfirmation(run) {
  return run.kind === "confirmation";
}

// Confirmation runs come apart from the array runs (`confirmation_runs`).
export function confirmationRuns(study) {
  const extra = study.confirmation_runs || [];
  return [...extra, ...(study.runs || []).filter(isConfirmation)].sort((a, b) => Number(a.number) - Number(b.number));
}

// Every run of the study: the array's, then the confirmation runs.
export function everyRun(study) {
  return [...studyRuns(study), ...confirmationRuns(study)];
}

export function factorList(study) {
  return (study.factors || []).map((f) => ({ name: f.name, unit: f.unit || "", levels: f.levels || [], parameter: f.parameter }));
}

// The orthogonal-array runs, without confirmation runs, in run order.
export function studyRuns(study) {
  return (study.runs || []).filter((r) => !isConfirmation(r)).sort((a, b) => Number(a.number) - Number(b.number));
}

export function replicateCount(study) {
  return Number(study.replicates) || Math.max(1, ...studyRuns(study).map((r) => Number(r.replicate_count) || 1));
}

export function allObserved(study) {
  const runs = studyRuns(study);
  return runs.length > 0 && runs.every((r) => (r.observations || []).length > 0);
}

export function runMean(run) {
  const v = (run.observations || []).map((o) => Number(o.value)).filter(Number.isFinite);
  return v.length ? v.reduce((a, b) => a + b, 0) / v.length : null;
}
