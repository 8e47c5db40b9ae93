% A rule file whose second action is ill-formed: its preconditions are not goal/5 terms.
rule(polished(P),
     template(_, polish(P), [], uncertainty_check(none, []), [polished(P)], []),
     []).

rule(painted(P),
     template(_, paint(P), [clean(P)], uncertainty_check(none, []), [painted(P)], []),
     []).
