#!/bin/sh
# Benchmark of probe-render-sphere against Mitsuba 3 (llvm_ad_rgb) on the same scene:
# the default scene (512x512, sphere + ground) lit by a probe + one directional light, 2 threads.
# Not a test: run by hand on a quiet machine, after bench/render/setup-mitsuba.sh,
#   bench/run-render.sh [BUILD_DIR] [VENV]
# and copy the tables into bench/README.md. Work files (probes, references, renders) go to
# $BENCH_DIR (default /tmp/probe-bench-render); references are kept and reused.
#   SCENES       "sky:4096 roo:1024": scene:reference spp. sky = probe-sky CIE clear sky, sun at
#                35 deg elevation, map azimuth 60 (2048x1024); roo = rooitou_park_1k.hdr from
#                $PROBES_DIR (default /work/shared/probes). Each through probe-sun-extract.
#   SPPS         "16 64 256"    THREADS 2    NOISE_SCENES "sky"    MEMORY_WIDTH 16384 (0: skip)
#   NOISE_REF_SPP  spp of the sun-in-map reference (default: the scene's reference spp)
#   STEPS        "check refs sweep time noise memory" (any subset, in this order; sweep is not in
#                the default)
#   MI_BEST_sky, MI_BEST_roo   mitsuba_scene.py render options of "Mitsuba at its best" for the
#                scene (e.g. "--sun-weight 3", "--separate 0.25"): the time step also times it
#                and sets ours against it at equal time. Chosen by the sweep step:
#   MI_SWEEP     ";"-separated option sets the sweep renders each scene with, at SWEEP_SPP (64)
#                spp, once each (second render in the process): RMSE against Mitsuba's
#                reference, and RMSE x sqrt(render s), the figure of merit to choose by
set -eu
build=${1:-build}
venv=${2:-build-bench/venv}
here=$(cd "$(dirname "$0")" && pwd)
dir=${BENCH_DIR:-/tmp/probe-bench-render}
probes=${PROBES_DIR:-/work/shared/probes}
scenes=${SCENES:-"sky:4096 roo:1024"}
spps=${SPPS:-"16 64 256"}
threads=${THREADS:-2}
noise_scenes=${NOISE_SCENES:-sky}
mem_w=${MEMORY_WIDTH:-16384}
steps=${STEPS:-"check refs time noise memory"}
mkdir -p "$dir"
build=$(cd "$build" && pwd)
venv=$(cd "$venv" && pwd)
render="$build/apps/probe-render-sphere"
py="$venv/bin/python"
ms="$here/render/mitsuba_scene.py"
cmpy="$here/render/compare.py"
export DRJIT_LIBLLVM_PATH=${DRJIT_LIBLLVM_PATH:-/usr/lib/x86_64-linux-gnu/libLLVM-14.so}
[ -x "$render" ] || { echo "run-render.sh: no $render (build probe-render-sphere)" >&2; exit 66; }
[ -x "$py" ] || { echo "run-render.sh: no $py (run bench/render/setup-mitsuba.sh)" >&2; exit 66; }
has() { case " $steps " in *" $1 "*) return 0 ;; esac; return 1; }
sweep=${MI_SWEEP:-"--sun-weight 1;--sun-weight 2;--sun-weight 4;--sun-weight 8;--separate 0.25;--separate 0.5;--separate 0.75"}
sweep_spp=${SWEEP_SPP:-64}
log() { echo "$*" >&2; }

# Scenes: NAME -> $dir/NAME_cut.exr + NAME_lights.json (probe + one directional light) and
# $dir/NAME_map.* (the sun left in the map).
make_scene() {
  case $1 in
    sky)
      [ -f "$dir/sky_map.exr" ] || "$build/apps/probe-sky" -q --sun-elevation 35 --sun-azimuth 60 --width 2048 \
        -o "$dir/sky_map.exr" --truth "$dir/sky_truth.json"
      src="$dir/sky_map.exr" ;;
    roo) src="$probes/rooitou_park_1k.hdr" ;;
    *) echo "run-render.sh: unknown scene $1" >&2; exit 64 ;;
  esac
  [ -f "$dir/$1_cut.exr" ] || "$build/apps/probe-sun-extract" -q "$src" -o "$dir/$1_cut.exr" --lights-out "$dir/$1_lights.json"
  eval "map_$1=\$src"
}
timed() {  # timed CMD...: runs it, prints "wall_s peak_MB" then the command's stdout line
  /usr/bin/time -f '%e %M' -o "$dir/t" "$@" > "$dir/t.out"
  read -r s k < "$dir/t"
  echo "$s $((k / 1024)) $(tail -n 1 "$dir/t.out")"
}
jget() { "$py" -c "import json,sys; d=json.loads(sys.argv[1]); print($2)" "$1"; }
rmse() { "$py" "$cmpy" rmse "$1" "$2"; }

for sc in $scenes; do make_scene "${sc%%:*}"; done
for s in $noise_scenes; do make_scene "$s"; done
log "load: $(uptime)"

if has check; then
  echo "## Envmap frame check (Mitsuba envmap vs our lat-long, 1024x512 index map)"
  echo '```'
  "$py" "$ms" check-envmap --width 1024 --height 512 -o "$dir/envmap_check.exr"
  echo '```'
fi

if has refs; then
  echo "## References: ours vs Mitsuba"
  echo
  echo "| scene | spp | ours s | Mitsuba s | ratio of means (R,G,B) | per-pixel rel. diff mean / p99 | 8x8-block mean / p99 | sphere 8x8 ratio | ground 8x8 ratio |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for sc in $scenes; do
    s=${sc%%:*} n=${sc#*:}
    a="$dir/ref_ours_${s}_$n.exr" b="$dir/ref_mi_${s}_$n.exr"
    to="" tm=""
    [ -f "$a" ] || { log "reference $a"; to=$(timed "$render" "$dir/${s}_cut.exr" --lights "$dir/${s}_lights.json" --spp "$n" --seed 1000 --threads "$threads" -q -o "$a" | cut -d' ' -f1); }
    [ -f "$b" ] || { log "reference $b"; tm=$(timed "$py" "$ms" render "$dir/${s}_cut.exr" --lights "$dir/${s}_lights.json" --spp "$n" --passes $((n >= 256 ? n / 256 : 1)) --seed 1000 --threads "$threads" -o "$b" | cut -d' ' -f1); }
    j=$("$py" "$cmpy" agree "$a" "$b")
    echo "| $s | $n | ${to:-(kept)} | ${tm:-(kept)} | $(jget "$j" "','.join(str(x) for x in d['ratio_of_means_rgb'])") | $(jget "$j" "'%.4f / %.4f' % (d['pixel']['mean'], d['pixel']['p99'])") | $(jget "$j" "'%.4f / %.4f' % (d['block8']['mean'], d['block8']['p99'])") | $(jget "$j" "d['sphere_block8']['ratio_of_means']") | $(jget "$j" "d['ground_block8']['ratio_of_means']") |"
  done
  echo
fi

if has sweep; then
  echo "## Mitsuba's emitter sampling: sweep at $sweep_spp spp (load at start: $(uptime | sed 's/.*load average: //'))"
  echo
  echo "Render s: the second mi.render in the process (kernels in memory). RMSE against Mitsuba's reference (default configuration). FOM = RMSE x sqrt(render s)."
  echo
  echo "| scene | options | render s | RMSE | rel | FOM |"
  echo "|---|---|---|---|---|---|"
  for sc in $scenes; do
    s=${sc%%:*} n=${sc#*:}
    rm="$dir/ref_mi_${s}_$n.exr"
    echo "$sweep" | tr ';' '\n' | while read -r opts; do
      j=$("$py" "$ms" render "$dir/${s}_cut.exr" --lights "$dir/${s}_lights.json" --spp "$sweep_spp" --seed 1 --threads "$threads" --repeat 2 $opts -o "$dir/sweep.exr")
      r1=$(jget "$j" "d['render_s'][1]")
      set -- $(rmse "$dir/sweep.exr" "$rm")
      echo "| $s | $opts | $r1 | $1 | $2 | $(awk -v e="$1" -v t="$r1" 'BEGIN{printf "%.4g", e * sqrt(t)}') |"
    done
  done
  echo
fi

if has time; then
  echo "## Wall time and RMSE, $threads threads (load at start: $(uptime | sed 's/.*load average: //'))"
  echo
  echo "Wall: whole process, best of 3. Render: ours = the render loop; Mitsuba = first mi.render in the process (JIT kernels from the warm disk cache) / second mi.render (kernels in memory); cold = first render with an empty kernel cache. RMSE on linear RGB over all pixels against each renderer's own reference (rel = / mean of the reference), and against the other's reference. FOM = RMSE x sqrt(wall s), lower is better."
  echo
  echo "| scene | renderer | spp | wall s | render s | peak MB | RMSE (own ref) | rel | RMSE (other ref) | FOM |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  for sc in $scenes; do
    s=${sc%%:*} n=${sc#*:}
    ro="$dir/ref_ours_${s}_$n.exr" rm="$dir/ref_mi_${s}_$n.exr"
    for spp in $spps; do
      bw=999999 br=0 bm=0
      for _ in 1 2 3; do
        set -- $(timed sh -c "\"$render\" \"$dir/${s}_cut.exr\" --lights \"$dir/${s}_lights.json\" --spp $spp --seed 1 --threads $threads -v -o \"$dir/ours_${s}_$spp.exr\" 2>&1 | sed -n 's/.* in \([0-9.e+-]*\) s\$/\1/p'")
        if awk -v a="$1" -v b="$bw" 'BEGIN{exit !(a < b)}'; then bw=$1 bm=$2 br=$3; fi
      done
      set -- $(rmse "$dir/ours_${s}_$spp.exr" "$ro"); e=$1 rel=$2
      x=$(rmse "$dir/ours_${s}_$spp.exr" "$rm" | cut -d' ' -f1)
      fom=$(awk -v e="$e" -v t="$bw" 'BEGIN{printf "%.4g", e * sqrt(t)}')
      echo "| $s | ours | $spp | $bw | $br | $bm | $e | $rel | $x | $fom |"
      eval "ours_w_$spp=$bw ours_e_$spp=$e"
      mw=999999 mr0=999999 mr1=999999 mm=0
      for _ in 1 2 3; do
        set -- $(timed "$py" "$ms" render "$dir/${s}_cut.exr" --lights "$dir/${s}_lights.json" --spp "$spp" --seed 1 --threads "$threads" --repeat 2 -o "$dir/mi_${s}_$spp.exr")
        w=$1 m=$2 j=$(tail -n 1 "$dir/t.out")
        r0=$(jget "$j" "d['render_s'][0]") r1=$(jget "$j" "d['render_s'][1]")
        if awk -v a="$w" -v b="$mw" 'BEGIN{exit !(a < b)}'; then mw=$w mm=$m; fi
        mr0=$(awk -v a="$r0" -v b="$mr0" 'BEGIN{print (a < b) ? a : b}')
        mr1=$(awk -v a="$r1" -v b="$mr1" 'BEGIN{print (a < b) ? a : b}')
      done
      cold=$(mkdir -p "$dir/home-cold" && rm -rf "$dir/home-cold/.drjit" && HOME="$dir/home-cold" "$py" "$ms" render "$dir/${s}_cut.exr" --lights "$dir/${s}_lights.json" --spp "$spp" --seed 1 --threads "$threads" -o "$dir/mi_cold.exr")
      cold=$(jget "$cold" "d['render_s'][0]")
      # The process wall with --repeat 2 contains a second render: take it out.
      mw1=$(awk -v a="$mw" -v b="$mr1" 'BEGIN{printf "%.3f", a - b}')
      set -- $(rmse "$dir/mi_${s}_$spp.exr" "$rm"); e=$1 rel=$2
      x=$(rmse "$dir/mi_${s}_$spp.exr" "$ro" | cut -d' ' -f1)
      fom=$(awk -v e="$e" -v t="$mw1" 'BEGIN{printf "%.4g", e * sqrt(t)}')
      fomr=$(awk -v e="$e" -v t="$mr1" 'BEGIN{printf "%.4g", e * sqrt(t)}')
      echo "| $s | Mitsuba | $spp | $mw1 | $mr0 / $mr1 (cold $cold) | $mm | $e | $rel | $x | $fom (render-only $fomr) |"
      eval "ow=\$ours_w_$spp oe=\$ours_e_$spp"
      eq=$(awk -v e="$oe" -v t="$ow" -v tm="$mw1" 'BEGIN{printf "%.4g", e * sqrt(t / tm)}')
      q=$(awk -v a="$eq" -v b="$e" 'BEGIN{printf "%.3f", a / b}')
      eqlines="${eqlines:-}| $s | default | $spp | $mw1 | $eq | $e | $q |
"
      eval "best=\${MI_BEST_$s:-}"
      if [ -n "$best" ]; then
        bw=999999 br1=999999 bm=0
        for _ in 1 2 3; do
          set -- $(timed "$py" "$ms" render "$dir/${s}_cut.exr" --lights "$dir/${s}_lights.json" --spp "$spp" --seed 1 --threads "$threads" --repeat 2 $best -o "$dir/mibest_${s}_$spp.exr")
          w=$1 m=$2 j=$(tail -n 1 "$dir/t.out")
          r1=$(jget "$j" "d['render_s'][1]")
          if awk -v a="$w" -v b="$bw" 'BEGIN{exit !(a < b)}'; then bw=$w bm=$m; fi
          br1=$(awk -v a="$r1" -v b="$br1" 'BEGIN{print (a < b) ? a : b}')
        done
        bw1=$(awk -v a="$bw" -v b="$br1" 'BEGIN{printf "%.3f", a - b}')
        set -- $(rmse "$dir/mibest_${s}_$spp.exr" "$rm"); e=$1 rel=$2
        x=$(rmse "$dir/mibest_${s}_$spp.exr" "$ro" | cut -d' ' -f1)
        fom=$(awk -v e="$e" -v t="$bw1" 'BEGIN{printf "%.4g", e * sqrt(t)}')
        echo "| $s | Mitsuba best ($best) | $spp | $bw1 | - / $br1 | $bm | $e | $rel | $x | $fom |"
        eq=$(awk -v e="$oe" -v t="$ow" -v tm="$bw1" 'BEGIN{printf "%.4g", e * sqrt(t / tm)}')
        q=$(awk -v a="$eq" -v b="$e" 'BEGIN{printf "%.3f", a / b}')
        eqlines="${eqlines:-}| $s | best ($best) | $spp | $bw1 | $eq | $e | $q |
"
      fi
    done
  done
  echo
  echo "Equal wall time: ours' RMSE scaled to Mitsuba's process wall time (RMSE ~ 1/sqrt(t))."
  echo
  echo "| scene | Mitsuba configuration | Mitsuba spp | Mitsuba wall s | ours RMSE at that time | Mitsuba RMSE | ours / Mitsuba |"
  echo "|---|---|---|---|---|---|---|"
  printf '%s' "${eqlines:-}"
  echo
  log "load at end: $(uptime)"
fi

if has noise; then
  echo "## Noise: sun left in the map vs extracted as a light, mis vs bsdf (ours, equal spp, $threads threads)"
  echo
  echo "RMSE (linear RGB, all pixels) against the same scene's high-spp --sampling mis reference; rel = / mean of the reference. Wall: one run, whole process."
  echo
  echo "| scene | sun | sampling | spp | wall s | RMSE | rel |"
  echo "|---|---|---|---|---|---|---|"
  for s in $noise_scenes; do
    n=4096
    for sc in $scenes; do [ "${sc%%:*}" = "$s" ] && n=${sc#*:}; done
    n=${NOISE_REF_SPP:-$n}
    eval "map=\$map_$s"
    rin="$dir/ref_ours_${s}inmap_$n.exr" rcut="$dir/ref_ours_${s}_$n.exr"
    [ -f "$rin" ] || { log "reference $rin"; "$render" "$map" --spp "$n" --seed 1000 --threads "$threads" -q -o "$rin"; }
    [ -f "$rcut" ] || { log "reference $rcut"; "$render" "$dir/${s}_cut.exr" --lights "$dir/${s}_lights.json" --spp "$n" --seed 1000 --threads "$threads" -q -o "$rcut"; }
    # mis-nosplit: --no-map-split (the map as one distribution), where the renderer has it.
    nosplit=""
    "$render" --help | grep -q -- --no-map-split && nosplit=mis-nosplit
    for sun in map light; do
      for mode in mis $nosplit bsdf; do
        [ $sun = light ] && [ $mode = mis-nosplit ] && continue  # the cut map has no sun to split off
        case $mode in mis-nosplit) opts="--sampling mis --no-map-split" ;; *) opts="--sampling $mode" ;; esac
        for spp in $spps; do
          o="$dir/noise_${s}_${sun}_${mode}_$spp.exr"
          if [ $sun = map ]; then
            set -- $(timed "$render" "$map" --spp "$spp" --seed 1 $opts --threads "$threads" -q -o "$o"); ref=$rin
          else
            set -- $(timed "$render" "$dir/${s}_cut.exr" --lights "$dir/${s}_lights.json" --spp "$spp" --seed 1 $opts --threads "$threads" -q -o "$o"); ref=$rcut
          fi
          w=$1
          set -- $(rmse "$o" "$ref")
          echo "| $s | $([ $sun = map ] && echo 'in the map' || echo 'extracted (light)') | $mode | $spp | $w | $1 | $2 |"
        done
      done
    done
    j=$("$py" "$cmpy" agree "$rin" "$rcut")
    echo
    echo "$s: sun-in-map reference vs extracted reference: ratio of means $(jget "$j" "d['ratio_of_means_rgb']"), 8x8-block rel. diff mean / p99 $(jget "$j" "'%.4f / %.4f' % (d['block8']['mean'], d['block8']['p99'])")"
    echo
  done
fi

if has memory && [ "$mem_w" -gt 0 ]; then
  echo "## Memory: sampling tables of a ${mem_w}x$((mem_w / 2)) probe"
  echo
  p="$dir/mem_${mem_w}.exr"
  [ -f "$p" ] || "$build/bench/make_probe" "$mem_w" zip "$p"
  echo '```'
  "$build/bench/env_tables" "$p"
  set -- $(timed "$render" "$p" --width 16 --height 16 --spp 1 --threads "$threads" -q -o "$dir/mem_render.exr")
  echo "probe-render-sphere 16x16 1 spp on it: wall $1 s, peak RSS $2 MB"
  echo '```'
fi
