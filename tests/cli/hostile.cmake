# Hostile and mistaken inputs: each is refused with its documented exit status and a
# message naming the field, the option or the limit (probe/core/limits.h), or handled; and none
# leaves a file behind. Inputs are in*, outputs ok* (NO_LEFTOVERS).
set(H_SKY "probe-sky -q --width 64 --sun-elevation 35 --sun-scale 0.2 -o in.exr > /dev/null")
set(H_CUT "${H_SKY} && probe-sun-extract -q in.exr -o in.cut.exr --lights-out in.l.json > /dev/null")
set(H_OPEN "printf '%70000s' | tr ' ' '['")
set(H_CLOSE "printf '%70000s' | tr ' ' ']'")
set(H_DEEP "JSON nested deeper than the limit of 64 levels")
set(H_NO_OK "${NO_LEFTOVERS} && test -z \"$(ls -A | grep '^ok')\"")
# A light of the given rgb_irradiance, as a whole lights document.
function(h_light_doc var rgb)
  set(${var} "printf '{\"format\":\"probe-lights/1\",\"lights\":[{\"azimuth_deg\":0,\"elevation_deg\":35,\"illuminance_lux\":1000,\"rgb_irradiance\":[${rgb}]}]}' > in.h.json" PARENT_SCOPE)
endfunction()

# 1. JSON nested 70,000 deep (at the top, in a light, in probe) crashed the recursive copy.
cli_test(hostile.deep-json-top RC 65 SETUP "${H_CUT} && (${H_OPEN} && ${H_CLOSE}) > in.deep.json"
  CMD "probe-compensate in.cut.exr --lights in.deep.json --lights-out ok.json" STDERR "\"in.deep.json\": ${H_DEEP}"
  CHECK "${H_NO_OK}")
cli_test(hostile.deep-json-in-light RC 65
  SETUP "${H_CUT} && (printf '{\"format\":\"probe-lights/1\",\"lights\":[{\"azimuth_deg\":0,\"elevation_deg\":30,\"x\":' && ${H_OPEN} && ${H_CLOSE} && printf '}]}') > in.deep.json"
  CMD "probe-render-sphere in.cut.exr --lights in.deep.json -o ok.exr --width 16 --height 16 --spp 1"
  STDERR "\"in.deep.json\": ${H_DEEP}" CHECK "${H_NO_OK}")
cli_test(hostile.deep-json-in-probe RC 65
  SETUP "${H_CUT} && (printf '{\"format\":\"probe-lights/1\",\"probe\":{\"x\":' && ${H_OPEN} && ${H_CLOSE} && printf '},\"lights\":[]}') > in.deep.json"
  CMD "probe-reconstruct in.cut.exr --lights in.deep.json --lat 53.27 --lon 34.32 --date 2005-06-21 -o ok.exr --lights-out ok.json"
  STDERR "\"in.deep.json\": ${H_DEEP}" CHECK "${H_NO_OK}")
cli_test(hostile.deep-json-in-attribute RC 65
  SETUP "(printf '#?RADIANCE\\nFORMAT=32-bit_rle_rgbe\\nPROBE_LIGHTS={\"format\":\"probe-lights/1\",\"lights\":[],\"x\":' && ${H_OPEN} && ${H_CLOSE} && printf '}\\n\\n-Y 2 +X 4\\n' && head -c 32 /dev/zero | tr '\\000' '\\200') > in.hdr"
  CMD "probe-compensate in.hdr --lights-out ok.json" STDERR "\"in.hdr \\(probe:lights\\)\": ${H_DEEP}" CHECK "${H_NO_OK}")
# Brackets inside strings are not nesting.
cli_test(hostile.brackets-in-strings RC 0
  SETUP "${H_CUT} && sed 's/\"nits_rule\"/\"x\": \"[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\",&/' in.l.json > in.b.json"
  CMD "probe-compensate -q in.cut.exr --lights in.b.json --lights-out ok.json" CHECK "grep -q '\"x\": \"\\[\\[\\[' ok.json")

# An input that is not a regular file (a FIFO) is refused before it is opened (it could not be
# read twice, nor its size checked); timeout turns a hang on the open into a failure.
cli_test(hostile.input-fifo RC 66 SETUP "mkfifo ok.fifo" CMD "timeout 20 probe-range ok.fifo"
  STDERR "not a regular file")

# 2. Outputs that are not regular files are written through; a link is followed; one file twice
# is refused.
cli_test(hostile.output-fifo RC 0 SETUP "${H_SKY} && mkfifo ok.fifo"
  CMD "(timeout 10 cat ok.fifo > ok.got 2> /dev/null &) && probe-sun-extract -q in.exr --lights-out ok.fifo > /dev/null"
  CHECK "sleep 1 && test -p ok.fifo && grep -q '\"format\": \"probe-lights/1\"' ok.got && ${NO_LEFTOVERS}")
cli_test(hostile.output-symlink RC 0 SETUP "${H_SKY} && echo old > ok.real.json && ln -s ok.real.json ok.link.json"
  CMD "probe-sun-extract -q in.exr --lights-out ok.link.json > /dev/null"
  CHECK "test -L ok.link.json && grep -q probe-lights/1 ok.real.json && ${NO_LEFTOVERS}")
cli_test(hostile.output-dangling-symlink RC 0 SETUP "${H_SKY} && ln -s ok.new.json ok.link.json"
  CMD "probe-sun-extract -q in.exr --lights-out ok.link.json > /dev/null"
  CHECK "test -L ok.link.json && grep -q probe-lights/1 ok.new.json && ${NO_LEFTOVERS}")
# A link to /proc/self/fd/1 (as /dev/stdout is) writes into the pipe; the link stays.
cli_test(hostile.output-link-to-stdout RC 0 SETUP "${H_SKY} && ln -s /proc/self/fd/1 ok.stdout"
  CMD "probe-sun-extract -q in.exr --lights-out ok.stdout | grep -c probe-lights/1" STDOUT "^1\n$"
  CHECK "test -L ok.stdout && ${NO_LEFTOVERS}")
cli_test(hostile.two-outputs-one-file RC 64 SETUP "${H_SKY}" CMD "probe-sun-extract in.exr -o ok.exr --lights-out ok.exr"
  STDERR "--lights-out ok.exr and -o ok.exr are the same file" CHECK "${H_NO_OK}")
cli_test(hostile.two-outputs-one-file-by-link RC 64 SETUP "${H_CUT} && touch ok.l.json && ln -s ok.l.json ok.alias.json"
  CMD "probe-compensate in.cut.exr --bake -o ok.alias.json --lights-out ok.l.json"
  STDERR "--lights-out ok.l.json and -o ok.alias.json are the same file"
  CHECK "${NO_LEFTOVERS} && test ! -s ok.l.json")
# Device nodes need mknod (root): copies of /dev/null and /dev/full, never the system's own.
execute_process(COMMAND id -u OUTPUT_VARIABLE H_UID OUTPUT_STRIP_TRAILING_WHITESPACE)
if(H_UID STREQUAL "0")
  cli_test(hostile.output-device RC 0 SETUP "${H_SKY} && mknod ok.null c 1 3"
    CMD "probe-sun-extract -q in.exr --lights-out ok.null" CHECK "test -c ok.null && ${NO_LEFTOVERS}")
  cli_test(hostile.output-full-device RC 74 SETUP "${H_SKY} && mknod ok.full c 1 7"
    CMD "probe-sun-extract -q in.exr --lights-out ok.full" STDERR "\"ok.full\": writing: No space left on device"
    CHECK "test -c ok.full && ${NO_LEFTOVERS}")
endif()

# 3. Invalid UTF-8 in a name goes into JSON as U+FFFD; huge headers and sizes name the limit.
cli_test(hostile.utf8-name RC 0 SETUP "${H_SKY} && cp in.exr \"$(printf 'in\\377.exr')\""
  CMD "probe-sun-extract --json \"$(printf 'in\\377.exr')\" --lights-out ok.json"
  STDOUT "^{\"file\":\"in�.exr\"" CHECK "grep -q \"$(printf 'in\\357\\277\\275.exr')\" ok.json")
cli_test(hostile.huge-pfm-header RC 65 SETUP "printf 'PF\\n30000 30000\\n-1.0\\n' > in.pfm && truncate -s 10800000020 in.pfm"
  CMD "probe-convert in.pfm -o ok.exr"
  STDERR "\"in.pfm\": a 30000x30000 image \\(900000000 pixels\\) is more than the limit of 268435456 pixels"
  CHECK "${H_NO_OK}")
cli_test(hostile.huge-rgbe-header RC 65
  SETUP "printf '#?RADIANCE\\nFORMAT=32-bit_rle_rgbe\\n\\n-Y 46340 +X 46340\\n' > in.hdr && truncate -s 8589000000 in.hdr"
  CMD "probe-convert in.hdr -o ok.exr"
  STDERR "\"in.hdr\": a 46340x46340 image \\(2147395600 pixels\\) is more than the limit of 268435456 pixels"
  CHECK "${H_NO_OK}")
cli_test(hostile.render-size RC 64 SETUP "${H_SKY}" CMD "probe-render-sphere in.exr --width 65536 --height 65536 -o ok.exr"
  STDERR "--width and --height: a 65536x65536 image \\(4294967296 pixels\\) is more than the limit" CHECK "${H_NO_OK}")
cli_test(hostile.convert-size RC 64 SETUP "${H_SKY}" CMD "probe-convert in.exr --width 1000000 -o ok.exr"
  STDERR "--width: a 1000000x500000 image .* more than the limit of 268435456 pixels" CHECK "${H_NO_OK}")
cli_test(hostile.sky-size RC 64 CMD "probe-sky --width 65536 --sun-elevation 30 -o ok.exr"
  STDERR "--width: a 65536x32768 image \\(2147483648 pixels\\) is more than the limit" CHECK "${H_NO_OK}")
cli_test(hostile.threads RC 64 CMD "probe-range --threads 100000 in.exr" STDERR "--threads: Value 100000 not in range 0 to 1024")
cli_test(hostile.sky-threads RC 64 CMD "probe-sky --threads 100000 --sun-elevation 30 -o ok.exr"
  STDERR "--threads: Value 100000 not in range 0 to 1024" CHECK "${H_NO_OK}")

# 4. Non-finite or impossible numbers refused where they enter, naming the field.
cli_test(hostile.radiance-exposure-tiny RC 65
  SETUP "printf '#?RADIANCE\\nFORMAT=32-bit_rle_rgbe\\nEXPOSURE=1e-320\\n\\n-Y 2 +X 4\\n' > in.hdr && head -c 32 /dev/zero | tr '\\000' '\\200' >> in.hdr"
  CMD "probe-range --json in.hdr" STDOUT "\"exit_status\":65"
  STDERR "\"in.hdr\": the radiance-exposure rule gives inf cd/m² per unit, not a positive finite number")
# An EXR float attribute is NAME\0float\0, its size (4) and its value: 28 bytes after the name.
function(h_patch_attr var name bytes)
  set(${var} "${H_SKY} && pos=$(grep -obUa '${name}' in.exr | head -1 | cut -d: -f1) && printf '${bytes}' | dd of=in.exr bs=1 seek=$((pos + 28)) conv=notrunc 2> /dev/null" PARENT_SCOPE)
endfunction()
h_patch_attr(H_NITS_INF "probe:nitsPerUnit" "\\000\\000\\200\\177")
cli_test(hostile.file-nits-inf RC 65 SETUP "${H_NITS_INF}"
  CMD "probe-sun-extract in.exr --lights-out ok.json" STDERR "\"in.exr\": its probe:nitsPerUnit is inf, not a positive finite number"
  CHECK "${H_NO_OK}")
h_patch_attr(H_ORIENTATION_NAN "probe:orientation" "\\000\\000\\300\\177")
cli_test(hostile.file-orientation-nan RC 65 SETUP "${H_ORIENTATION_NAN}"
  CMD "probe-convert in.exr -o ok.exr" STDERR "\"in.exr\": its probe:orientation is nan, not a finite number"
  CHECK "${H_NO_OK}")
cli_test(hostile.light-no-illuminance RC 65
  SETUP "${H_CUT} && sed 's/\"illuminance_lux\": [0-9.e+]*/\"illuminance_lux\": 0/' in.l.json > in.z.json"
  CMD "probe-compensate in.cut.exr --lights in.z.json --lights-out ok.json"
  STDERR "\"in.z.json\": light 1 has no illuminance to scale \\(lights\\[0\\].illuminance_lux is 0 or missing\\)"
  CHECK "${H_NO_OK}")
h_light_doc(H_HUGE "1e308,1e308,1e308")
cli_test(hostile.light-huge-rgb RC 65 SETUP "${H_CUT} && ${H_HUGE}"
  CMD "probe-render-sphere in.cut.exr --lights in.h.json -o ok.exr --width 16 --height 16 --spp 1"
  STDERR "\"in.h.json\": lights\\[0\\].rgb_irradiance must be 3 numbers within 0…1e20" CHECK "${H_NO_OK}")
h_light_doc(H_NEG "-1,1,1")
cli_test(hostile.light-negative-rgb RC 65 SETUP "${H_CUT} && ${H_NEG}"
  CMD "probe-reconstruct in.cut.exr --lights in.h.json --lat 53.27 --lon 34.32 --date 2005-06-21 --lights-out ok.json"
  STDERR "\"in.h.json\": lights\\[0\\].rgb_irradiance must be 3 numbers within 0…1e20" CHECK "${H_NO_OK}")
cli_test(hostile.sky-exposure-overflow RC 64 CMD "probe-sky --width 64 --sun-elevation 30 --exposure-ev 1e4 -o ok.exr --truth ok.json"
  STDERR "these options make pixel values beyond a 32-bit float's range" CHECK "${H_NO_OK}")
cli_test(hostile.sky-sun-overflow RC 64 CMD "probe-sky --width 64 --sun-elevation 30 --sun-illuminance 1e308 -o ok.exr"
  STDERR "these options make pixel values beyond a 32-bit float's range" CHECK "${H_NO_OK}")
cli_test(hostile.table-roughness-nan RC 64 CMD "probe-render-sphere --make-table paint --roughness nan -o ok.brdf"
  STDERR "--roughness: must be a finite number, not nan" CHECK "${H_NO_OK}")

# 5. A write to standard output that failed is an I/O error (74), after --help and --version too.
foreach(case "help|--help" "version|--version" "json|--json in.exr" "table|in.exr")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 key)
  list(GET parts 1 args)
  cli_test(hostile.stdout-full-${key} RC 74 SETUP "${H_SKY}" CMD "probe-range ${args} > /dev/full"
    STDERR "probe-range: error: \"-\": cannot write standard output")
endforeach()
cli_test(hostile.stdout-full-compensate RC 74 SETUP "${H_CUT}" CMD "probe-compensate in.cut.exr --json > /dev/full"
  STDERR "cannot write standard output: No space left on device")
cli_test(hostile.stdout-full-validate RC 74 SETUP "${H_SKY}"
  CMD "probe-render-sphere in.exr --validate --validate-samples 1000 --json > /dev/full"
  STDERR "cannot write standard output: No space left on device")
# With SIGPIPE ignored (as some callers leave it), a closed pipe is EPIPE: 74, not 0.
cli_test(hostile.stdout-closed-pipe RC 0 SETUP "${H_SKY}"
  CMD "trap '' PIPE && (sleep 1 && probe-range --json in.exr || echo $? > ok.rc) | true"
  STDERR "cannot write standard output: Broken pipe" CHECK "sleep 1 && test \"$(cat ok.rc)\" = 74")

# 6. Several outputs: all or none.
cli_test(hostile.second-output-uncreatable RC 73 CMD "probe-sky --width 64 --sun-elevation 30 -o ok.exr --truth nodir/t.json"
  STDERR "\"nodir/t.json\": cannot create output" CHECK "${H_NO_OK}")
cli_test(hostile.render-png-uncreatable RC 73 SETUP "${H_SKY}"
  CMD "probe-render-sphere in.exr -o ok.exr --png nodir/x.png --width 16 --height 16 --spp 1"
  STDERR "\"nodir/x.png\": cannot create output" CHECK "${H_NO_OK}")

# 7. Option values out of range are usage errors (64); a directory is not an input (66).
foreach(case "--temperature -300|--temperature: air temperature .* is outside"
             "--elevation -1e9|--elevation: elevation .* is outside"
             "--delta-t 1e308|--delta-t: Delta T .* is outside"
             "--dut1 5|--dut1: UT1 - UTC .* is outside")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 opt)
  list(GET parts 1 msg)
  string(REGEX REPLACE "[^a-z0-9]+" "-" key "${opt}")
  cli_test(hostile.sunpos${key} RC 64 CMD "echo '2024-06-01T12:00Z 50 30' | probe-sunpos ${opt}" STDERR "${msg}")
endforeach()
cli_test(hostile.sunpos-directory RC 66 SETUP "mkdir in.d" CMD "probe-sunpos in.d" STDERR "\"in.d\": is a directory, not a file")
cli_test(hostile.lights-directory RC 66 SETUP "${H_CUT} && mkdir in.d" CMD "probe-compensate in.cut.exr --lights in.d --lights-out ok.json"
  STDERR "\"in.d\": is a directory, not a file" CHECK "${H_NO_OK}")
cli_test(hostile.table-directory RC 66 SETUP "${H_SKY} && mkdir in.d"
  CMD "probe-render-sphere in.exr --material table:in.d -o ok.exr --width 16 --height 16"
  STDERR "\"in.d\": is a directory, not a file" CHECK "${H_NO_OK}")
cli_test(hostile.sky-pixel-outside RC 64 SETUP "${H_CUT}"
  CMD "probe-reconstruct in.cut.exr --lights in.l.json --lat 53.27 --lon 34.32 --date 2005-06-21 --afternoon --sky-pixel 99999,99999 -o ok.exr"
  STDERR "--sky-pixel 99999,99999: outside the 64x32 probe" CHECK "${H_NO_OK}")
cli_test(hostile.orientation-nan RC 64 CMD "probe-range --orientation nan in.exr" STDERR "--orientation: must be a finite number, not nan")
cli_test(hostile.exposure-nan RC 64 CMD "probe-sky --width 64 --sun-elevation 30 --exposure-ev nan -o ok.exr"
  STDERR "--exposure-ev: must be a finite number, not nan" CHECK "${H_NO_OK}")
cli_test(hostile.seed-negative RC 64 CMD "probe-render-sphere in.exr --seed -1 -o ok.exr" STDERR "--seed: must not be negative: -1")
# A writer's message names the target, not the hidden temporary it wrote.
cli_test(hostile.message-names-target RC 64 SETUP "${H_SKY}" CMD "probe-convert in.exr -o ok.xyz"
  STDERR "^probe-convert: error: \"ok.xyz\": no image format" CHECK "${H_NO_OK}")

# 8. Resource bounds.
cli_test(hostile.too-many-lights RC 65
  SETUP "${H_CUT} && seq 10001 | sed 's/.*/{\"azimuth_deg\":0,\"elevation_deg\":30}/' | paste -sd, | sed -e 's/^/{\"format\":\"probe-lights\\/1\",\"lights\":[/' -e 's/$/]}/' > in.many.json"
  CMD "probe-compensate in.cut.exr --lights in.many.json --lights-out ok.json"
  STDERR "\"in.many.json\": 10001 lights, more than the limit of 10000" CHECK "${H_NO_OK}")
# Why 1e-4: the rotation resamples; energy is renormalised to the input's (convert.cmake).
cli_test(hostile.rotate-huge RC 0 SETUP "${H_SKY}" CMD "probe-convert --json in.exr --rotate-deg 1e308 -o ok.exr"
  STDOUT "\"energy_ratio_out_in\":(0\\.9999|1\\.0000|1\\.0,)")
