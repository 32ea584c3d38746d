/* The compiled backend's model file (uvwaves_model.bin, records of
 * uvwaves/kernel/abi.py written by the build from the FMU's variables): the
 * variables and their start values, the parameters' checks, what the FMU is
 * (the plant, a law by number, a device) and, for a plant built for a vehicle
 * file, that vehicle (abi.TABLE). See compiled.h. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "compiled.h"

int model_read(Slave *slave, Model *model, char *why, size_t size)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/%s", slave->resources, UVWAVES_MODEL_FILE);
    FILE *stream = fopen(path, "rb");
    if (stream == NULL) {
        snprintf(why, size, "the FMU has no %s (its model has no compiled form)",
                 UVWAVES_MODEL_FILE);
        return STATUS_DISCARD;
    }
    ModelRecord *header = &model->header;
    int ok = fread(header, sizeof(*header), 1, stream) == 1 &&
             header->magic == (int64_t)UVWAVES_MODEL_MAGIC && header->n_variables > 0 &&
             header->n_variables < 100000 && header->n_allowed >= 0 && header->n_allowed < 100000 &&
             (header->n_table == 0 || header->n_table == UVWAVES_TABLE_SIZE) &&
             slave_allocate(slave, (int)header->n_variables) == STATUS_OK;
    int n = ok ? slave->n : 0;
    VariableRecord *variables = ok ? calloc((size_t)n, sizeof(VariableRecord)) : NULL;
    model->allowed = ok ? calloc((size_t)header->n_allowed + 1, sizeof(AllowedRecord)) : NULL;
    model->start_reals = ok ? calloc((size_t)n, sizeof(double)) : NULL;
    model->start_integers = ok ? calloc((size_t)n, sizeof(int32_t)) : NULL;
    slave->name_buffer = ok ? calloc((size_t)n, sizeof(variables->name)) : NULL;
    model->table =
        ok && header->n_table > 0 ? calloc((size_t)header->n_table, sizeof(double)) : NULL;
    ok = ok && variables != NULL && model->allowed != NULL && model->start_reals != NULL &&
         model->start_integers != NULL && slave->name_buffer != NULL &&
         (header->n_table == 0 || model->table != NULL) &&
         fread(variables, sizeof(VariableRecord), (size_t)n, stream) == (size_t)n &&
         fread(model->allowed, sizeof(AllowedRecord), (size_t)header->n_allowed, stream) ==
             (size_t)header->n_allowed &&
         fread(model->table, sizeof(double), (size_t)header->n_table, stream) ==
             (size_t)header->n_table;
    fclose(stream);
    for (int vr = 0; ok && vr < n; ++vr) {
        VariableRecord *variable = &variables[vr];
        char *name = slave->name_buffer + (size_t)vr * sizeof(variable->name);
        memcpy(name, variable->name, sizeof(variable->name) - 1);
        slave->names[vr] = name;
        slave->types[vr] = (char)variable->type;
        slave->causalities[vr] = (char)variable->causality;
        if (variable->type == UVWAVES_TYPE_INTEGER)
            model->start_integers[vr] = isnan(variable->start) ? 0 : (int32_t)variable->start;
        else
            model->start_reals[vr] = variable->start;
    }
    for (int64_t i = 0; ok && i < header->n_allowed; ++i) {
        AllowedRecord *allowed = &model->allowed[i];
        ok = allowed->reference >= 0 && allowed->reference < n && allowed->when < n &&
             allowed->n_when <= 4 && allowed->n_choices <= 8;
        allowed->text[sizeof(allowed->text) - 1] = '\0';
    }
    header->guid[sizeof(header->guid) - 1] = '\0';
    free(variables);
    if (!ok) snprintf(why, size, "its %s is unreadable or of another build", UVWAVES_MODEL_FILE);
    return ok ? STATUS_OK : STATUS_DISCARD;
}

int model_find_variable(const Slave *slave, const char *name)
{
    for (int vr = 0; vr < slave->n; ++vr)
        if (strcmp(slave->names[vr], name) == 0) return vr;
    return -1;
}

void model_start_values(Slave *slave, const Model *model)
{
    memcpy(slave->reals, model->start_reals, (size_t)slave->n * sizeof(double));
    memcpy(slave->integers, model->start_integers, (size_t)slave->n * sizeof(int32_t));
}

double model_value(const Slave *slave, int64_t vr)
{
    return slave->types[vr] == UVWAVES_TYPE_INTEGER ? (double)slave->integers[vr]
                                                    : slave->reals[vr];
}

int model_check_parameters(Slave *slave, const Model *model, char *message, size_t size)
{
    for (int64_t i = 0; i < model->header.n_allowed; ++i) {
        AllowedRecord *allowed = &model->allowed[i];
        if (allowed->when >= 0) {
            double other = model_value(slave, allowed->when);
            int applies = 0;
            for (int64_t k = 0; k < allowed->n_when; ++k)
                applies |= other == allowed->when_values[k];
            if (!applies) continue;
        }
        double value = model_value(slave, allowed->reference);
        int ok = 0;
        if (allowed->kind == UVWAVES_ALLOWED_CHOICE) {
            for (int64_t k = 0; k < allowed->n_choices; ++k) ok |= value == allowed->choices[k];
        } else {
            ok = (allowed->kind != UVWAVES_ALLOWED_REAL || isfinite(value)) &&
                 (allowed->above ? value > allowed->low : value >= allowed->low) &&
                 value <= allowed->high;
        }
        if (ok) continue;
        int real = allowed->kind == UVWAVES_ALLOWED_REAL;
        Slot slots[] = {
            {"name", 0.0, slave->names[allowed->reference], 0},
            {"value", value, NULL, slave->types[allowed->reference] == UVWAVES_TYPE_INTEGER},
            {"allowed", 0.0, real && !isfinite(value) ? UVWAVES_NOT_FINITE : allowed->text, 0}};
        slave_render(message, size, UVWAVES_FAILURE, slots, 3);
        return STATUS_ERROR;
    }
    return STATUS_OK;
}
