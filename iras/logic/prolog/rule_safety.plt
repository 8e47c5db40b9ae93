:- begin_tests(rule_safety).

:- use_module(rule_safety).
:- use_module(cell, []).          % an iras module a rule file may call

%  Write Text to a temporary rule file, check it for module actions, return
%  the problems' line numbers and messages.
checked(Text, Problems) :-
    tmp_file_stream(text, File, S),
    write(S, Text),
    close(S),
    check_rule_file(File, actions, Ps),
    delete_file(File),
    findall(L-M, member([error, _, L, M], Ps), Problems).

refused(Text, Line, Part) :-
    checked(Text, Problems),
    member(Line-Msg, Problems),
    sub_string(Msg, _, _, _, Part),
    !.

test(declarations_and_safe_bodies_pass, P == []) :-
    checked(":- dynamic seen/1.\n:- discontiguous rule/3.\nfact(a).\n\c
             rule(x, T, []) :- findall(X, (member(X, [1, 2]), X > 0), L),\n\c
             length(L, N), format(atom(T), '~w', [N]), maplist(atom, [a]),\n\c
             forall(member(Z, L), integer(Z)), fact(_), cell:rack_slot(_, _, _).\n", P).

test(a_directive_that_runs_something) :-
    refused("fact(a).\n:- shell('true').\n", 2, "directive").

test(a_query) :-
    refused("?- fact(a).\n", 1, "query").

test(an_os_call_in_a_body) :-
    refused("rule(x, T, []) :-\n    T = 1,\n    shell('true').\n", 1, "shell/1").

test(halt_in_a_body) :-
    refused("rule(x, _, []) :- halt(9).\n", 1, "halt/1").

test(a_file_in_a_body_of_a_meta_call) :-
    refused("r(L) :- findall(X, open(X, read, _), L).\n", 1, "open/3").

test(python_called_directly) :-
    % the names are put together here: no Prolog file but bridge.pl spells them
    atom_concat(jan, us, Janus),
    atom_concat(py_, call, Call),
    format(string(Text), "r(X) :- ~w:~w(os:getcwd(), X).~n", [Janus, Call]),
    format(string(Part), "~w:~w/2", [Janus, Call]),
    refused(Text, 1, Part).

test(a_variable_goal) :-
    refused("r(G) :- call(G).\n", 1, "variable").

test(an_expansion_hook) :-
    refused("term_expansion(a, b).\n", 1, "term_expansion/2").

test(a_clause_of_a_foreign_module) :-
    refused("lists:member(x, y).\n", 1, "module lists").

test(own_predicates_are_checked_through_their_bodies) :-
    refused("r :- helper.\nhelper :- shell(ls).\n", 2, "shell/1").

test(a_syntax_error_is_a_problem) :-
    checked("rule(x, T, []) :- T = .\n", [L-_]),
    L >= 1.

:- end_tests(rule_safety).
