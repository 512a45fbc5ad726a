# The probe's cases beyond those it started with (sourced by hostile.sh, which defines exe, src,
# work, cell, coll, tiny, small, huge, expect, signal, check and status_of; run from $work).
box=$work/box.toml
printf '[scene]\ntype = "box"\n[grains]\nn = 100\n[run]\nsteps = 3000000\n' > "$box"
bigbox=(--set grains.n=400)
fifo=$work/fifo
mkfifo "$fifo"
echo "not a folder" > afile
mkdir -p adir
one_line_short() { # NAME CODE -- COMMAND: exit CODE, one line of at most 240 characters
  local name=$1 code=$2; shift 3
  local out rc
  out=$(timeout 60 "$@" 2>&1 < /dev/null); rc=$?
  out=$(grep -v '^Run with --help' <<< "$out")
  if [ "$rc" != "$code" ]; then bad "$name" "exit $rc, expected $code: $out"; return; fi
  if [ "$(grep -c . <<< "$out")" != 1 ] || [ "${#out}" -gt 240 ]; then bad "$name" "not one short line: $out"; return; fi
  ok "$name"
}

echo "== item 1, more: every long command under SIGINT and SIGTERM"
setsid "$exe" campaign "$long" --out cg --quiet > "$work/sig.log" 2>&1 &
gpid=$!
for _ in $(seq 600); do [ -e cg/a/V_1/checkpoint.ckpt ] && break; sleep 0.1; done
kill -INT -- "-$gpid" 2>/dev/null; wait "$gpid"; rc=$?
if [ "$rc" = 130 ]; then ok "campaign: Ctrl-C to the process group"; else bad "campaign: Ctrl-C to the process group" "exit $rc: $(tail -c 300 sig.log)"; fi
check "campaign Ctrl-C: campaign.json interrupted" '[ "$(status_of cg/campaign.json)" = interrupted ]'
expect "campaign rerun after Ctrl-C" 0 "" -- "$exe" campaign "$long" --out cg --quiet
check "campaign rerun after Ctrl-C bit-exact" 'for r in a/V_1 a/V_0.5 b/V_1 b/V_0.5; do cmp -s ref/$r/final.ckpt cg/$r/final.ckpt || exit 1; done'
signal "run SIGINT" INT r2/checkpoint.ckpt 130 -- "$exe" run "$cell" "${small[@]}" --quiet --until-steady --out r2 &&
  expect "run --resume after SIGINT" 0 "" -- "$exe" run --resume r2 --quiet
"$exe" run "$cell" "${small[@]}" --quiet --until-steady --out rref > /dev/null 2>&1
check "run --resume after SIGINT bit-exact" 'cmp -s rref/final.ckpt r2/final.ckpt && cmp -s rref/profiles.csv r2/profiles.csv'
signal "prepare SIGTERM" TERM p2/checkpoint.ckpt 143 -- "$exe" prepare "$cell" "${small[@]}" --quiet --out p2 &&
  expect "prepare --resume after SIGTERM" 0 "" -- "$exe" prepare --resume p2 --quiet
check "prepare --resume bit-exact" 'cmp -s pc/prepared.ckpt p2/prepared.ckpt'
"$exe" sweep "$cell" "${small[@]}" --quiet --V 1,0.5 --out sref > /dev/null 2>&1
signal "sweep SIGTERM" TERM s2/V_0.5/checkpoint.ckpt 143 -- "$exe" sweep "$cell" "${small[@]}" --quiet --V 1,0.5 --out s2 &&
  expect "sweep again after SIGTERM" 0 "" -- "$exe" sweep "$cell" "${small[@]}" --quiet --V 1,0.5 --out s2
check "sweep again bit-exact" 'cmp -s sref/sweep.csv s2/sweep.csv && cmp -s sref/V_0.5/final.ckpt s2/V_0.5/final.ckpt'
expect "sweep again after SIGINT" 0 "" -- "$exe" sweep "$cell" "${small[@]}" --quiet --V 1,0.5 --out s1
check "sweep again after SIGINT bit-exact" 'cmp -s sref/sweep.csv s1/sweep.csv'
signal "converge SIGINT" INT cv2/converge_state.json 130 -- "$exe" converge "$cell" "${small[@]}" --quiet --set steady.measure_travel=60 \
  --from pc/prepared.ckpt --vary run.dt_over_tc=0.02,0.03,0.04 --batches 2 --out cv2 &&
  expect "converge again after SIGINT" 0 "" -- "$exe" converge "$cell" "${small[@]}" --quiet --set steady.measure_travel=60 \
    --from pc/prepared.ckpt --vary run.dt_over_tc=0.02,0.03,0.04 --batches 2 --out cv2
check "converge after SIGINT and after SIGTERM: the same results (timings aside)" '[ "$(cut -d, -f1-6,14- cv/converge.csv)" = "$(cut -d, -f1-6,14- cv2/converge.csv)" ]'
for sig in INT TERM; do
  code=$([ $sig = INT ] && echo 130 || echo 143)
  signal "gui --headless (box) SIG$sig" $sig hd$sig/frames/frame_000001.png $code -- env COUETTE_FFMPEG=/nonexistent "$exe" gui "$box" --headless --out hd$sig &&
    check "gui --headless SIG$sig: interrupted, state saved" '[ "$(status_of hd'$sig'/summary.json)" = interrupted ] && [ -e hd'$sig'/checkpoint.ckpt ]'
done
mkdir -p dflt
signal "default command (headless demo) SIGTERM" TERM dflt/out/frames/frame_000001.png 143 -- env -C dflt COUETTE_FFMPEG=/nonexistent "$exe" --headless &&
  check "default command SIGTERM: summary interrupted" '[ "$(status_of dflt/out/summary.json)" = interrupted ]'

echo "== item 2, more: results kept, one run per folder"
expect "run with --vtk" 0 "" -- "$exe" run "$coll" --quiet --vtk 50 --out vt
expect "rerun without --vtk (--force)" 0 "" -- "$exe" run "$coll" --quiet --force --out vt
check "rerun without --vtk left no VTK files" '[ ! -e vt/vtk ] && [ ! -e vt/couette.pvd ]'
expect "gui --headless --out on a folder holding a run" 2 "--force replaces them" -- env COUETTE_FFMPEG=/nonexistent "$exe" gui "$coll" --headless --out vt
expect "gui --headless --force replaces it" 0 "" -- env COUETTE_FFMPEG=/nonexistent "$exe" gui "$coll" --headless --force --out vt
printf '[campaign]\nname = "t"\nV = [1.0]\n[[chain]]\nname = "/tmp/abs"\nscene = "%s"\n' "$cell" > abs.toml
expect "campaign chain named by an absolute path" 2 "" -- "$exe" campaign abs.toml --out ab
printf '[campaign]\nname = "t"\nV = [1.0]\n[[chain]]\nname = "x/../../y"\nscene = "%s"\n' "$cell" > up2.toml
expect "campaign chain name climbing out" 2 "" -- "$exe" campaign up2.toml --out up2
printf '[campaign]\nname = "t"\nV = [1.0]\n[[chain]]\nname = "a"\nscene = "%s"\n[[chain]]\nname = "a"\nscene = "%s"\n' "$cell" "$cell" > twice.toml
expect "campaign: two chains of one name" 2 "" -- "$exe" campaign twice.toml --out tw
expect "campaign --one outside the campaign" 2 "" -- "$exe" campaign "$tiny" --out c2 --one ../../x/V_1
expect "campaign --one of no run" 2 "" -- "$exe" campaign "$tiny" --out c2 --one a/V_7
# Two commands into one folder: the second is refused at once and names the first's pid.
"$exe" run "$cell" "${small[@]}" --set steady.measure_travel=100000 --quiet --until-steady --out busy > /dev/null 2>&1 &
bpid=$!
for _ in $(seq 600); do [ -e busy/checkpoint.ckpt ] && break; sleep 0.1; done
expect "two runs into one --out" 2 "in use by pid $bpid" -- "$exe" run "$cell" "${small[@]}" --quiet --until-steady --out busy
expect "run --force into a folder in use" 2 "in use by pid $bpid" -- "$exe" run "$cell" "${small[@]}" --quiet --force --steps 10 --out busy
expect "prepare into a folder in use" 2 "in use by pid $bpid" -- "$exe" prepare "$cell" "${small[@]}" --quiet --force --out busy
expect "sweep into a folder in use" 2 "in use by pid $bpid" -- "$exe" sweep "$cell" "${small[@]}" --quiet --force --V 1 --out busy
expect "--resume of a run still running" 2 "in use by pid $bpid" -- "$exe" run --resume busy --quiet
expect "converge into a folder in use" 2 "in use by pid $bpid" -- "$exe" converge "$coll" --quiet --vary run.dt_over_tc=0.02,0.03 --out busy
kill -INT "$bpid"; wait "$bpid"; rc=$?
check "the first run goes on untouched, then saves on SIGINT" '[ '$rc' = 130 ] && [ "$(status_of busy/summary.json)" = interrupted ] && [ -e busy/checkpoint.ckpt ]'
"$exe" campaign "$long" --out cbusy --quiet > /dev/null 2>&1 &
cpid=$!
for _ in $(seq 600); do [ -e cbusy/a/V_1/checkpoint.ckpt ] && break; sleep 0.1; done
expect "two campaigns into one --out" 2 "in use by pid $cpid" -- "$exe" campaign "$long" --out cbusy --quiet
wait "$cpid"
check "the first campaign ends as if alone" 'for r in a/V_1 b/V_0.5; do cmp -s ref/$r/final.ckpt cbusy/$r/final.ckpt || exit 1; done'

echo "== item 3, more: no option ignored"
for c in "run $coll" "prepare $cell" "sweep $cell --V 1" "converge $coll --vary run.dt_over_tc=0.02,0.03" "campaign $tiny" "gui $coll --headless"; do
  # shellcheck disable=SC2086
  expect "--out \"\" ($c)" 2 "an empty folder name" -- "$exe" $c --out ""
done
expect "gui --headless on a box scene" 0 "" -- env COUETTE_FFMPEG=/nonexistent "$exe" gui "$box" --headless --set run.steps=3000 --out hb
for o in "--size 640x480" "--colouring spin" "--cache cc" "--exit-after 5" "--max-fps 10" "--trails" "--classroom" "--pin 3"; do
  # shellcheck disable=SC2086
  expect "gui --headless with $o" 2 "not used by --headless" -- "$exe" gui "$coll" --headless --out hz $o
done
expect "--cache on a box run" 2 "only a couette scene" -- "$exe" run "$box" --cache cc --out bx
expect "--from on a collision" 2 "only a couette scene" -- "$exe" run "$coll" --from pc/prepared.ckpt --out bx
expect "--until-steady on a box" 2 "only a couette scene" -- "$exe" run "$box" --until-steady --out bx
expect "run --resume with --steps" 2 "cannot be given" -- "$exe" run --resume r1 --steps 10
expect "run --resume with --frames" 2 "cannot be given" -- "$exe" run --resume r1 --frames 10
expect "run --resume with --set" 2 "cannot be given" -- "$exe" run --resume r1 --set cell.n=60
expect "--steps with --time" 2 "" -- "$exe" run "$coll" --steps 10 --time 1 --out bx
for o in "--partition x" "--sbatch=--account=x" "--time 1:00:00"; do
  # shellcheck disable=SC2086
  expect "campaign $o without --slurm" 2 "" -- "$exe" campaign "$tiny" --out dry2 --dry-run $o
done
expect "gui --force without --headless" 2 "only with --headless" -- "$exe" gui "$coll" --force

echo "== item 4, more: nonsense refused"
for k in cell.n=100 box.Lx=20 drive.V_theta=2; do
  expect "$k on a collision" 2 "" -- "$exe" run "$coll" --set "$k" --out bx
done
expect "converge --vary drive.V_theta on a collision" 2 "" -- "$exe" converge "$coll" --vary drive.V_theta=1,2 --out cvx
for v in nan abc -1; do
  expect "converge --vary run.dt_over_tc=$v" 2 "" -- "$exe" converge "$coll" --vary "run.dt_over_tc=0.02,$v" --out cvx
done
expect "campaign --slurm --time abc" 2 "Slurm time limit" -- "$exe" campaign "$tiny" --out sl --slurm --dry-run --time abc
expect "--size without frames" 2 "--size" -- "$exe" run "$coll" --size 12x --out bx
expect "--colouring without frames" 2 "--colouring" -- "$exe" run "$coll" --colouring rainbow --out bx
expect "a newline inside --set" 2 "" -- "$exe" run "$coll" --set $'material.mu=0.3\nmaterial.e=5' --out bx
expect "gui --max-fps -1" 2 "--max-fps" -- "$exe" gui "$coll" --max-fps -1
expect "gui --exit-after -3" 2 "--exit-after" -- "$exe" gui "$coll" --exit-after -3
expect "gui --steps-per-frame -5" 2 "--steps-per-frame" -- "$exe" gui "$coll" --steps-per-frame -5
expect "gui --pin -5" 2 "--pin" -- "$exe" gui "$coll" --pin -5
expect "gui --max-fps nan" 2 "--max-fps" -- "$exe" gui "$coll" --max-fps nan

echo "== item 6: the right class of error"
expect "cell.n = 1" 2 "cell.n" -- "$exe" run "$cell" --set cell.n=1 --steps 10 --out e6
expect "material.kappa = 10" 2 "kappa" -- "$exe" run "$cell" --set material.kappa=10 --steps 10 --out e6
expect "collision.d1 = 1e-9" 2 "collision.d1" -- "$exe" run "$coll" --set collision.d1=1e-9 --out e6
expect "clipped_e at e = 0.1354" 2 "0.13558" -- "$exe" run "$coll" --set material.normal=clipped_e --set material.e=0.1354 --out e6
expect "clipped_e at e = 0.13563 runs" 0 "" -- "$exe" run "$coll" --quiet --set material.normal=clipped_e --set material.e=0.13563 --out e6b

echo "== item 7: messages"
expect "a value and its limit apart" 2 "" -- "$exe" run "$coll" --set run.integrator=gear --set run.dt_over_tc=0.107970000001 --out m7
check "a value and its limit print different digits" '! grep -qE ", ([0-9.e+-]+) \(got \1\)" <<< "$("$exe" run "$coll" --set run.integrator=gear --set run.dt_over_tc=0.107970000001 --out m7 2>&1)"'
one_line_short "--vtk 0 short" 2 -- "$exe" run "$coll" --vtk 0 --out m7
one_line_short "--jobs 0 short" 2 -- "$exe" campaign "$tiny" --jobs 0 --out m7
one_line_short "material.e = 1e308 short" 2 -- "$exe" run "$coll" --set material.e=1e308 --out m7
for o in "run $coll --steps" "run $coll --vtk" "run $coll --frames" "campaign $tiny --jobs" "converge $coll --vary run.dt_over_tc=0.02,0.03 --batches" "gui $coll --exit-after" "gui $coll --pin" "gui $coll --steps-per-frame"; do
  # shellcheck disable=SC2086
  expect "${o##* } 99999999999999999999" 2 "99999999999999999999 overflows" -- "$exe" $o 99999999999999999999 --out m7
done
expect "--jobs 3000000000 (past int)" 2 "3000000000 overflows" -- "$exe" campaign "$tiny" --jobs 3000000000 --out m7
expect "--steps 0x10" 2 "whole number" -- "$exe" run "$coll" --steps 0x10 --out m7
expect "--steps 010 is ten steps" 0 "" -- "$exe" run "$coll" --quiet --steps 010 --out st10
check "--steps 010 ran 10 steps" '[ "$(python3 -c "import json; print(json.load(open(\"st10/summary.json\"))[\"steps\"])")" = 10 ]'
expect "--time 1e999" 2 "1e999 overflows" -- "$exe" run "$coll" --time 1e999 --out m7
expect "--steps past run.steps' range names --steps" 2 "couette: --steps: run.steps" -- "$exe" run "$coll" --steps 2000000000000 --out m7
expect "--set range error names the --set" 2 "--set material.e=5" -- "$exe" run "$coll" --set material.e=5 --out m7
check "the --colouring error lists the 6 colourings" 'grep -q "velocity.*forces.*mobilisation.*spin.*order.*layer" <<< "$("$exe" run "$coll" --colouring rainbow --out m7 2>&1)"'
expect "a folder as a campaign file" 2 "is a folder, not a campaign file" -- "$exe" campaign adir
expect "a FIFO as a campaign file" 2 "is a FIFO" -- "$exe" campaign "$fifo"
expect "/dev/null as a campaign file" 2 "character device" -- "$exe" campaign /dev/null
expect "a FIFO as a scene" 2 "is a FIFO, not a scene file" -- "$exe" run "$fifo"
expect "/dev/null as a scene" 2 "character device, not a scene file" -- "$exe" run /dev/null
expect "a folder as a scene" 2 "is a folder, not a scene file" -- "$exe" run adir
expect "/dev/zero as --from" 2 "not a checkpoint" -- "$exe" run "$cell" --from /dev/zero --out m7
expect "a FIFO as --from" 2 "is a FIFO, not a checkpoint" -- "$exe" sweep "$cell" --V 1 --from "$fifo" --out m7
expect "a folder as converge.json" 2 "is a folder" -- "$exe" converge-replot adir --out x.png
expect "a FIFO as converge.json" 2 "is a FIFO" -- "$exe" converge-replot "$fifo" --out x.png
expect "--resume FILE" 2 "is a file, not a run folder" -- "$exe" run --resume afile
expect "prepare --resume FILE" 2 "is a file, not a run folder" -- "$exe" prepare --resume afile
expect "--resume of no folder" 2 "no such folder" -- "$exe" run --resume nothing_here
expect "--out FILE" 2 "is a file, not a folder" -- "$exe" run "$coll" --out afile
expect "--out /dev/null" 2 "character device, not a folder" -- "$exe" run "$coll" --out /dev/null
expect "campaign --out FILE" 2 "is a file, not a folder" -- "$exe" campaign "$tiny" --out afile
expect "--cache FILE" 2 "is a file, not a cache folder" -- "$exe" run "$cell" --cache afile --out m7
expect "--movie FOLDER" 2 "is a folder, not a movie file" -- "$exe" run "$coll" --movie adir --out m7
expect "--movie FIFO" 2 "is a FIFO" -- "$exe" run "$coll" --movie "$fifo" --out m7
expect "--movie without .mp4" 2 ".mp4" -- "$exe" run "$coll" --movie m.avi --out m7
expect "compare-sectors of a file" 2 "is a file, not a run folder" -- "$exe" compare-sectors afile adir

echo "== checkpoints: well-formed, checksummed, impossible"
# edit_ckpt IN OUT OLD NEW: the first double OLD in the payload replaced by NEW, checksum resealed.
edit_ckpt() {
  python3 - "$@" << 'PY'
import struct, sys
src, dst, old, new = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
b = bytearray(open(src, 'rb').read())
n = struct.unpack_from('<Q', b, 16)[0]
at = b.find(struct.pack('<d', old), 24, 24 + n)
assert at > 0, "value not found"
b[at:at + 8] = struct.pack('<d', new)
h = 1469598103934665603
for c in b[24:24 + n]:
    h = ((h ^ c) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
struct.pack_into('<Q', b, 24 + n, h)
open(dst, 'wb').write(bytes(b))
PY
}
edit_ckpt pc/prepared.ckpt same.ckpt 10000 10000 && expect "a resealed, unedited checkpoint loads" 0 "" -- "$exe" run "$cell" "${small[@]}" --quiet --from same.ckpt --steps 10 --out ck0
# Through --resume, which takes the scene from the checkpoint (--from would first find that the
# scene's kappa differs from the file's). The first 10000.0 of the payload is the stored scene's
# kappa: refused as "checkpoint's scene is invalid"; the World's own values are the unit test's
# (Checkpoint.RefusesAPhysicallyImpossibleState).
mkdir -p ck1 && edit_ckpt busy/checkpoint.ckpt ck1/checkpoint.ckpt 10000 -10000 &&
  expect "a checksummed checkpoint with kappa < 0" 2 "ck1/checkpoint.ckpt: checkpoint" -- "$exe" run --resume ck1
expect "truncated checkpoint" 2 "" -- bash -c "head -c 1000 pc/prepared.ckpt > tr.ckpt; '$exe' run '$cell' --from tr.ckpt --steps 10 --out ck2"
expect "bit-flipped checkpoint" 2 "checksum" -- bash -c "python3 -c \"import sys; b=bytearray(open('pc/prepared.ckpt','rb').read()); b[len(b)//2]^=1; open('bf.ckpt','wb').write(b)\"; '$exe' run '$cell' --from bf.ckpt --steps 10 --out ck3"
