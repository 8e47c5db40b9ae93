% A rule file with a syntax error on line 4.
rule(broken(X),
     template(_, broken(X), [], uncertainty_check(none, []), [broken(X)], []),
     [] :- true.
