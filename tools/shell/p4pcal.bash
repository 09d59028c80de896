# bash completion for p4pcal: subcommands, then each subcommand's flags. Both are read from the
# tool itself (`p4pcal --commands`, `p4pcal <command> --help`), so they cannot drift from it.
# Installed to share/bash-completion/completions/p4pcal; or `source` this file.
_p4pcal() {
  local cur="${COMP_WORDS[COMP_CWORD]}" tool="${COMP_WORDS[0]}"
  if [[ ${COMP_CWORD} -eq 1 ]]; then
    COMPREPLY=($(compgen -W "$("${tool}" --commands 2>/dev/null | cut -f1) --help --version" -- "${cur}"))
    return
  fi
  if [[ "${cur}" == -* ]]; then
    local flags
    flags=$("${tool}" "${COMP_WORDS[1]}" --help 2>/dev/null | sed -n 's/^  \(--[a-z0-9-]*\).*/\1/p')
    COMPREPLY=($(compgen -W "${flags}" -- "${cur}"))
    return
  fi
  COMPREPLY=($(compgen -f -- "${cur}"))
}
complete -o filenames -o bashdefault -F _p4pcal p4pcal
