# Sourced by the training rounds' scripts (round10.sh, round11*.sh).
# train_run RUN OVERRIDES...: one resumable `"$PY" -m cgs.train OVERRIDES...` into the folder RUN
# (its log RUN.log); skipped once RUN/done exists, resumed from RUN/checkpoints/last.ckpt when
# an earlier try left one. Threads as the caller sets them (e.g. OMP_NUM_THREADS=1 train_run ...).
train_run() {
  local run=$1
  shift
  [ -f "$run/done" ] && return 0
  local resume=()
  [ -f "$run/checkpoints/last.ckpt" ] && resume=(ckpt_path="$run/checkpoints/last.ckpt")
  "$PY" -m cgs.train "$@" logger.save_dir="$run" hydra.run.dir="$run" "${resume[@]}" \
    > "$run.log" 2>&1
  touch "$run/done"
}
