# Sourced by the work benchmarks: the volumes they run on, made under $work/volumes (never in the shared
# folder): the real volumes of $shared/data/volumes (decompressed), two dense generated volumes (cloud,
# marschner-lobb) and a 16-bit one (cloud). Sets the array `volumes` to their header files.
shared=${VOLPERF_SHARED:-$root/../shared}
[ -d "$shared/data/volumes" ] || shared=/work/shared
mkdir -p "$work/volumes"
volumes=()
for gz in "$shared"/data/volumes/*.raw.gz; do
  stem=$(basename "$gz" .raw.gz)
  [ -f "$work/volumes/$stem.raw" ] || gunzip -c "$gz" >"$work/volumes/$stem.raw"
  cp -f "$shared/data/volumes/$stem.nhdr" "$work/volumes/$stem.nhdr"
  volumes+=("$work/volumes/$stem.nhdr")
done
gen() {  # kind X Y Z type name
  [ -f "$work/volumes/$6.nhdr" ] ||
    "$volperf" volumes generate --kind "$1" --dims "$2" "$3" "$4" --type "$5" --out "$work/volumes" --name "$6" >/dev/null
  volumes+=("$work/volumes/$6.nhdr")
}
gen cloud 128 128 128 uint8 cloud_128
gen marschner-lobb 96 96 96 uint8 marschner_lobb_96
gen cloud 160 160 96 uint16 cloud_160x160x96_uint16
