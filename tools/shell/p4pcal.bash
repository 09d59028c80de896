# SPDX-License-Identifier: Apache-2.0
# bash completion for p4pcal: subcommands, then each subcommand's flags and the values of those
# whose help lists them (--model=pinhole|opencv4|...). All are read from the tool itself
# (`p4pcal --commands`, `p4pcal <command> --help`), so they cannot drift from it.
# Installed to share/bash-completion/completions/p4pcal; or `source` this file.
_p4pcal_values() {
  # The lower-case alternatives of flag $3's placeholder in `$1 $2 --help`, one per line.
  "$1" "$2" --help 2>/dev/null | sed -n "s/^  $3=\([^ ]*\)$/\1/p" | tr '|' '\n' | grep -E '^[a-z0-9_]+$'
}
_p4pcal() {
  local cur="${COMP_WORDS[COMP_CWORD]}" tool="${COMP_WORDS[0]}" prev=""
  [[ ${COMP_CWORD} -gt 0 ]] && prev="${COMP_WORDS[COMP_CWORD-1]}"
  # bash splits --flag=value at '=' (COMP_WORDBREAKS): the flag is then two words back.
  [[ "${prev}" == "=" && ${COMP_CWORD} -gt 1 ]] && prev="${COMP_WORDS[COMP_CWORD-2]}"
  if [[ ${COMP_CWORD} -eq 1 ]]; then
    COMPREPLY=($(compgen -W "$("${tool}" --commands 2>/dev/null | cut -f1) --help --version" -- "${cur}"))
    return
  fi
  if [[ "${cur}" == --*=* ]]; then  # --flag=value
    local values
    values=$(_p4pcal_values "${tool}" "${COMP_WORDS[1]}" "${cur%%=*}")
    COMPREPLY=($(compgen -P "${cur%%=*}=" -W "${values}" -- "${cur#*=}"))
    return
  fi
  if [[ "${cur}" == -* ]]; then
    local flags
    flags=$("${tool}" "${COMP_WORDS[1]}" --help 2>/dev/null | sed -n 's/^  \(--[a-z0-9-]*\).*/\1/p')
    COMPREPLY=($(compgen -W "${flags}" -- "${cur}"))
    return
  fi
  if [[ "${prev}" == --* ]]; then  # the value of an enumerated flag
    local values
    values=$(_p4pcal_values "${tool}" "${COMP_WORDS[1]}" "${prev}")
    if [[ -n "${values}" ]]; then
      COMPREPLY=($(compgen -W "${values}" -- "${cur}"))
      return
    fi
  fi
  COMPREPLY=($(compgen -f -- "${cur}"))
}
complete -o filenames -o bashdefault -F _p4pcal p4pcal
