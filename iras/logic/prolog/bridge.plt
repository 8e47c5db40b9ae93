:- begin_tests(bridge).

:- use_module(bridge).

%  A rule that calls a registered Python predicate and uses its result.
norm_above(X, Y, Min) :-
    bridge:iras_call(hypot, [X, Y], H),
    H > Min.

test(python_result, H =:= 5.0) :-
    bridge:iras_call(hypot, [3, 4], H).

test(rule_calls_python) :-
    norm_above(3, 4, 4.9).

test(rule_calls_python_fails, [fail]) :-
    norm_above(3, 4, 5.1).

test(python_error_is_prolog_error,
     [error(python_error('InvalidValue', _))]) :-
    bridge:iras_call(hypot, [nan, 1], _).

test(unknown_predicate, [error(python_error('UnknownPredicate', _))]) :-
    bridge:iras_call(no_such_predicate, [], _).

test(bad_name, [error(type_error(atom, 42))]) :-
    bridge:iras_call(42, [], _).

test(dict_result, V == true) :-
    bridge:iras_call(versions, [], D),
    is_dict(D),
    get_dict(janus_swi, D, J),
    ( atom(J) -> V = true ; V = false ).

test(caught_python_error, Caught == yes) :-
    catch(bridge:iras_call(hypot, [nan, 1], _),
          error(python_error(_, _), _),
          Caught = yes).

test(python_text_of_a_python_error, T == 'invalid argument x of hypot: \'nan\' (must be a number, not NaN)') :-
    catch(bridge:iras_call(hypot, [nan, 1], _),
          error(python_error('InvalidValue', M), _),
          true),
    \+ atom(M),
    bridge:python_text(M, T).

test(python_text_of_prolog_text, T == already_text) :-
    bridge:python_text(already_text, T).

test(python_text_of_a_number, T == 42) :-
    bridge:python_text(42, T).

%  A rule file that halts is refused before it runs (rule_safety.pl).
test(rule_file_that_halts_is_refused) :-
    tmp_file_stream(text, File, S),
    format(S, ":- halt.~n", []),
    close(S),
    bridge:load_rule_file(File, bridge_halt_test, Problems),
    delete_file(File),
    memberchk([error, _, 1, Msg], Problems),
    sub_string(Msg, _, _, _, "not allowed in a rule file").

%  iras's own files load through load_source_file/3, where a halt while loading
%  is cancelled and reported, not obeyed.
test(source_file_that_halts_is_an_error,
     Msg == "the rule file calls halt: a rule file may not end the process") :-
    tmp_file_stream(text, File, S),
    format(S, ":- halt.~n", []),
    close(S),
    bridge:load_source_file(File, bridge_halt_test, Problems),
    delete_file(File),
    memberchk([error, _, _, Msg], Problems).

:- end_tests(bridge).
